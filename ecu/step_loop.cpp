// SPDX-License-Identifier: Apache-2.0
// A tiny ECU step loop for the cross build (Cortex-M4F): the full-order adaptive observer and
// the dual-mode controller of Chapter 6 (or, with EPCLUTCH_ECU_PREDICTIVE, the predictive on/off
// controller; with EPCLUTCH_ECU_EKF, the extended Kalman filter for the observer), built once
// from the presets, then one step per 1 ms tick. The I/O is volatile memory standing in for the ADC and the valve drivers.
// With EPCLUTCH_ECU_CONFIG, the ECU of a header `epclutch ecu-config` wrote (ecu_params.hpp: the
// recommended design), its fault monitor included, its parameters constants in flash.
#include "epclutch/control/presets.hpp"
#include "epclutch/estimation/kalman.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/sim/ecu.hpp"

namespace {
volatile double g_position_m = 0.0;   // from the position sensor
volatile double g_reference_m = 0.0;  // from the transmission controller
volatile double g_supply = 0.0, g_exhaust = 0.0;
volatile unsigned g_tick = 0;         // incremented by the 1 kHz timer interrupt
}  // namespace

#if defined(EPCLUTCH_ECU_CONFIG)
#include EPCLUTCH_ECU_CONFIG

int main() {
#ifdef EPCLUTCH_ECU_FLOAT
  ecu_params::Ecu<float> ecu(ecu_params::kEstimator, ecu_params::kController, ecu_params::kSupervision, ecu_params::kInitialPosition);
#else
  ecu_params::Ecu<> ecu(ecu_params::kEstimator, ecu_params::kController, ecu_params::kSupervision, ecu_params::kInitialPosition);
#endif
  unsigned last = 0;
  for (;;) {
    while (g_tick == last) {
    }
    last = g_tick;
    epclutch::Measurement m;
    m.t = ecu_params::kSamplePeriod * last;
    m.y = g_position_m;
    const epclutch::ControlDecision d = ecu.step(m, g_reference_m);
    g_supply = d.duties.supply;
    g_exhaust = d.duties.exhaust;
  }
}
#elif !defined(EPCLUTCH_ECU_EMPTY)
using namespace epclutch;
#ifdef EPCLUTCH_ECU_EKF
using ObserverParams = estimation::ExtendedKalmanFilterParams;
#else
using ObserverParams = estimation::FullOrderObserverParams;
#endif
#ifdef EPCLUTCH_ECU_FLOAT
using Observer = KindOf<ObserverParams, float>;  // single precision: the FPU of the Cortex-M4F
#ifdef EPCLUTCH_ECU_PREDICTIVE
using Controller = control::PredictiveControllerF;
#else
using Controller = control::DualModeControllerF;
#endif
#else
using Observer = KindOf<ObserverParams>;
#ifdef EPCLUTCH_ECU_PREDICTIVE
using Controller = control::PredictiveController;
#else
using Controller = control::DualModeController;
#endif
#endif

int main() {
  ObserverParams op;
  op.base.model = *plant::plant_preset("thesis-ch6");
  op.theta0 = {3.0, 6.0, 0.0, 0.0};
  op.d0 = 2500.0;
#ifdef EPCLUTCH_ECU_EKF
  op.noise.flow_scale0_std = 0.15;  // the recommended design's filter: each valve's flow capacity a state
  op.noise.flow_scale_rate_std = 0.01;
#endif
#ifdef EPCLUTCH_ECU_PREDICTIVE
  control::PredictiveControllerParams cp;  // the predictive controller over the observer's model
  cp.prediction_model = op.base.model;
  cp.prediction_valves = op.base.valves;
  // the recommended design's settings (scenarios/epclutch-recommended.toml)
  cp.settings.step = 1e-3;
  cp.settings.budget = 4000;
  cp.settings.sub_sample_closing = true;
  cp.settings.landing_rate = 0.5;
  cp.settings.landing_lead = 1e-4;
  cp.settings.max_brake = 0.014;
  cp.settings.brake_after = 0.095;
#else
  auto cp = control::DualModeControllerParams::of(*control::controller_preset("pre-prototype"));
  cp.epsilon = 1.2e-6;
#endif
  // the ECU's stages of the one loop (sim/ecu.hpp): estimate, decide, (supervise), observe; the
  // fault monitor compiled out here, so that the flash figure is the observer's and the controller's
  sim::Ecu<Observer, Controller, false> ecu(op, cp, sim::Supervision{}, op.base.model.initial_position);
  unsigned last = 0;
  for (;;) {
    while (g_tick == last) {
    }
    last = g_tick;
    Measurement m;
    m.t = 1e-3 * last;
    m.y = g_position_m;
    const ControlDecision d = ecu.step(m, g_reference_m);
    g_supply = d.duties.supply;
    g_exhaust = d.duties.exhaust;
  }
}
#else
// the same program without the controller and observer: the baseline of the size comparison
int main() {
  unsigned last = 0;
  for (;;) {
    while (g_tick == last) {
    }
    last = g_tick;
    g_supply = g_position_m > g_reference_m ? 0.0 : 1.0;
    g_exhaust = 0.0;
  }
}
#endif
