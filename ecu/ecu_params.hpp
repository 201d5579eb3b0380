// The ECU configuration of scenario epclutch-recommended: the ekf estimator and the predictive controller (their models, the valve
// delays they assume, their limits) and the fault monitor, as constants for the ECU core
// (epclutch/sim/ecu.hpp). Written by epclutch 0.1.0 ecu-config; write it again rather than edit it.
//
//   ecu_params::Ecu<> ecu(ecu_params::kEstimator, ecu_params::kController, ecu_params::kSupervision, ecu_params::kInitialPosition);
//   every ecu_params::kSamplePeriod: const epclutch::ControlDecision d = ecu.step(measurement, reference);
//
// Every value in SI units (m, s, Pa, kg, N, ...), each field documented in its struct's header.
// Ecu<float> runs the estimator and the controller in single precision (a Cortex-M4F's FPU);
// Ecu<double, false> compiles the fault monitor out.
#pragma once

#include <limits>

#include "epclutch/kinds.hpp"
#include "epclutch/sim/ecu.hpp"

namespace ecu_params {

inline constexpr const char* kScenario = "epclutch-recommended";
inline constexpr double kSamplePeriod = 0.001;  // [s]: one step per sample
inline constexpr double kInitialPosition = 0.0;  // [m]: held until the first finite reading

using EstimatorParams = epclutch::estimation::ExtendedKalmanFilterParams;  // observer.kind = "ekf"
using ControllerParams = epclutch::control::PredictiveControllerParams;  // controller.kind = "predictive"
template <class Scalar = double, bool Supervised = true>
using Ecu = epclutch::sim::Ecu<epclutch::KindOf<EstimatorParams, Scalar>, epclutch::KindOf<ControllerParams, Scalar>, Supervised>;

inline constexpr EstimatorParams kEstimator = {
  /* base */ {
    .base = {
      .model = {
        .mass = 10.0,
        .chamber = {
          .area_a = 0.0123,
          .area_b = 0.011848,
          .area_rod = 0.000452,
          .volume_a0 = 0.000148,
          .volume_b0 = 0.012,
          .ambient_pressure = 100000.0,
          .gas_constant = 288.0,
          .temperature = 293.0
        },
        .flow = {
          .density = 1.185,
          .supply_pressure = 950000.0,
          .conductance_supply = 1.7e-08,
          .conductance_exhaust = 3.25e-08,
          .conductance_restriction = 5e-08,
          .b_supply = 0.0,
          .b_exhaust = 0.0,
          .b_in = 0.0,
          .b_out = 0.0,
          .critical_ratio = 0.528,
          .duty_start_supply = 0.07,
          .duty_full_supply = 0.93,
          .duty_start_exhaust = 0.07,
          .duty_full_exhaust = 0.93
        },
        .friction = {
          .viscous = 2500.0,
          .coulomb = 200.0,
          .stiffness = 1000000.0,
          .deflection_damping = 0.0
        },
        .load = {
          .basis = epclutch::physics::LoadBasis(epclutch::physics::LoadBasis::Parts{
            .kind = epclutch::physics::LoadBasisKind::ThesisCh3,
            .n = 2,
            .n_knots = 3,
            .knots = {{0.0, 0.0005, 0.008, 0.0}},
            .fn = {{
              {
                .pieces = 3,
                .breaks = {{0.0, 0.0005, 0.0, 0.0}},
                .origin = {{0.0, 0.0, 0.0005, 0.0, 0.0}},
                .c = {{
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 1600000.0, -1600000000.0, 0.0}},
                  {{400.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}}
                }}
              },
              {
                .pieces = 4,
                .breaks = {{0.0, 0.0005, 0.008, 0.0}},
                .origin = {{0.0, 0.0, 0.0005, 0.008, 0.0}},
                .c = {{
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 100000.0, 0.0, 0.0}},
                  {{50.0, 100000.0, -6666666.666666667, 0.0}},
                  {{425.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}}
                }}
              },
              {
                .pieces = 1,
                .breaks = {{0.0, 0.0, 0.0, 0.0}},
                .origin = {{0.0, 0.0, 0.0, 0.0, 0.0}},
                .c = {{
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}}
                }}
              },
              {
                .pieces = 1,
                .breaks = {{0.0, 0.0, 0.0, 0.0}},
                .origin = {{0.0, 0.0, 0.0, 0.0, 0.0}},
                .c = {{
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}},
                  {{0.0, 0.0, 0.0, 0.0}}
                }}
              }
            }},
            .exp = {
              .k = 4000.0,
              .l = 500.0,
              .m = 20000.0
            }
          }),
          .theta = {{3.0, 6.0, 0.0, 0.0}}
        },
        .stroke = 0.025,
        .initial_position = 0.0
      },
      .valves = {
        .supply_delay = 0.002,
        .exhaust_delay = 0.0035,
        .min_open_interval = 0.0
      },
      .step = 0.0001,
      .sample_period = 0.001,
      .l_v = 2000.0,
      .l_m = 1e-05,
      .y_reject = 0.001
    },
    .noise = {
      .measurement_std = 9.86e-05,
      .measurement_bias = -1.83e-05,
      .position_std = 1e-06,
      .force_std = 20.0,
      .flow_std = 1e-06,
      .flow_relative_std = 0.05,
      .deflection_std = 0.01,
      .theta_rate_std = 0.05,
      .d_rate_std = 100.0,
      .theta0_std = 1.0,
      .d0_std = 2500.0,
      .innovation_gate = 6.0,
      .adaptive_noise_max = 10.0,
      .nis_window = 0.05,
      .flow_scale0_std = 0.15,
      .flow_scale_rate_std = 0.01,
      .flow_scale_min = 0.5,
      .flow_scale_max = 1.5
    },
    .bounds = {
      .theta_min = 0.0,
      .theta_max = 1000.0,
      .d_min = 0.0,
      .d_max = 100000.0
    },
    .freeze = {
      .threshold = 0.00041832437174904607,
      .window = 0.01,
      .debounce = 2
    },
    .theta0 = {{3.0, 6.0, 0.0, 0.0}},
    .d0 = 2500.0
  }
};

inline constexpr ControllerParams kController = {
  .prediction_model = {
    .mass = 10.0,
    .chamber = {
      .area_a = 0.0123,
      .area_b = 0.011848,
      .area_rod = 0.000452,
      .volume_a0 = 0.000148,
      .volume_b0 = 0.012,
      .ambient_pressure = 100000.0,
      .gas_constant = 288.0,
      .temperature = 293.0
    },
    .flow = {
      .density = 1.185,
      .supply_pressure = 950000.0,
      .conductance_supply = 1.7e-08,
      .conductance_exhaust = 3.25e-08,
      .conductance_restriction = 5e-08,
      .b_supply = 0.0,
      .b_exhaust = 0.0,
      .b_in = 0.0,
      .b_out = 0.0,
      .critical_ratio = 0.528,
      .duty_start_supply = 0.07,
      .duty_full_supply = 0.93,
      .duty_start_exhaust = 0.07,
      .duty_full_exhaust = 0.93
    },
    .friction = {
      .viscous = 2500.0,
      .coulomb = 200.0,
      .stiffness = 1000000.0,
      .deflection_damping = 0.0
    },
    .load = {
      .basis = epclutch::physics::LoadBasis(epclutch::physics::LoadBasis::Parts{
        .kind = epclutch::physics::LoadBasisKind::ThesisCh3,
        .n = 2,
        .n_knots = 3,
        .knots = {{0.0, 0.0005, 0.008, 0.0}},
        .fn = {{
          {
            .pieces = 3,
            .breaks = {{0.0, 0.0005, 0.0, 0.0}},
            .origin = {{0.0, 0.0, 0.0005, 0.0, 0.0}},
            .c = {{
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 1600000.0, -1600000000.0, 0.0}},
              {{400.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}}
            }}
          },
          {
            .pieces = 4,
            .breaks = {{0.0, 0.0005, 0.008, 0.0}},
            .origin = {{0.0, 0.0, 0.0005, 0.008, 0.0}},
            .c = {{
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 100000.0, 0.0, 0.0}},
              {{50.0, 100000.0, -6666666.666666667, 0.0}},
              {{425.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}}
            }}
          },
          {
            .pieces = 1,
            .breaks = {{0.0, 0.0, 0.0, 0.0}},
            .origin = {{0.0, 0.0, 0.0, 0.0, 0.0}},
            .c = {{
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}}
            }}
          },
          {
            .pieces = 1,
            .breaks = {{0.0, 0.0, 0.0, 0.0}},
            .origin = {{0.0, 0.0, 0.0, 0.0, 0.0}},
            .c = {{
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}},
              {{0.0, 0.0, 0.0, 0.0}}
            }}
          }
        }},
        .exp = {
          .k = 4000.0,
          .l = 500.0,
          .m = 20000.0
        }
      }),
      .theta = {{3.0, 6.0, 0.0, 0.0}}
    },
    .stroke = 0.025,
    .initial_position = 0.0
  },
  .prediction_valves = {
    .supply_delay = 0.002,
    .exhaust_delay = 0.0035,
    .min_open_interval = 0.0
  },
  .settings = {
    .horizon = 0.16,
    .max_hold = 0.1,
    .step = 0.001,
    .band = 0.0001,
    .opening_price = 2e-05,
    .terminal_weight = 0.3,
    .sample_period = 0.001,
    .budget = 4000.0,
    .rest_window = 0.05,
    .corrections_from_rest = true,
    .measured_position = false,
    .hold_filter = 0.02,
    .sub_sample_closing = true,
    .landing_rate = 0.5,
    .landing_min_travel = 0.002,
    .landing_lead = 0.0001,
    .max_brake = 0.014,
    .brake_min_travel = 0.002,
    .brake_band = 0.0002,
    .brake_after = 0.095
  }
};

inline constexpr epclutch::sim::Supervision kSupervision = {
  .enabled = false,
  .monitor = {
    .stroke = 0.025,
    .sample_period = 0.001,
    .range_margin = 0.001,
    .range_samples = 3,
    .rate_limit = 0.0015,
    .rate_count = 2,
    .rate_window = 100,
    .stuck_samples = 50,
    .noise_std = 9.85900603509299e-05,
    .noise_block = 500,
    .noise_fraction = 0.1,
    .response_time = 0.3,
    .response_motion = 0.0003,
    .stop_pressure_margin = 30000.0,
    .stop_time = 0.2,
    .stop_position = 0.0015,
    .ambient_pressure = 100000.0,
    .residual_limit = 0.0043,
    .residual_time = 0.2,
    .reset_count = 2,
    .reset_window = 3.0
  },
  .safe_action = epclutch::sim::SafeAction::Hold
};

}  // namespace ecu_params
