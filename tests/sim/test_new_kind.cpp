// Adding a controller kind (docs/architecture.md, "How to add a controller"): a bang-bang
// controller with hysteresis, written here as a user would write it in its own header. It meets
// the Controller concept, names itself for scenario files, runs in the one loop with every
// estimator, and its variant of kinds finds it by name. Used only by this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <variant>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/sim/loop.hpp"

using namespace epclutch;

namespace example {

class BangBangController;

//! Bang-bang with hysteresis: supply fully open below ref - band, exhaust above ref + band.
struct BangBangParams {
  static constexpr std::string_view kName = "bang-bang";  // [controller] kind = "bang-bang"
  // its own code in the trace's mode column: one no product kind has (6)
  static constexpr std::array<ModeName, 2> kModes = {kModeOff, ModeName{ControlMode{6}, "bang-bang"}};
  template <class T>
  using Kind = BangBangController;
  double band = 0.3e-3;  //!< half width of the hysteresis [m]
};

class BangBangController {
 public:
  using Params = BangBangParams;
  static constexpr bool kUsesState = false;             // the measured position is enough
  static constexpr ControlMode kMode = BangBangParams::kModes[1].code;
  static constexpr bool kUsesValvesInFlight = true;     // it looks at the commands in flight
  explicit BangBangController(const Params& p) noexcept : p_(p) {}
  ControlDecision decide(const ControlInput& in) noexcept {
    // what a predictive kind would plan with: the commands still on their way to the valves
    if (in.in_flight != nullptr) {
      for (int i = 0; i < in.in_flight->n_supply; ++i) lead = std::max(lead, in.in_flight->supply[static_cast<std::size_t>(i)].t - in.t);
      for (int i = 0; i < in.in_flight->n_exhaust; ++i) lead = std::max(lead, in.in_flight->exhaust[static_cast<std::size_t>(i)].t - in.t);
      pending += in.in_flight->n_supply + in.in_flight->n_exhaust;
    }
    const double e = in.reference - in.y_measured;
    if (e > p_.band) u_ = 1;
    if (e < -p_.band) u_ = -1;
    if (std::abs(e) < 0.5 * p_.band) u_ = 0;
    ControlDecision d;
    d.u = u_;
    d.duties = ValveCommand::from_switched(u_);
    d.mode = u_ == 0 ? ControlMode::Off : kMode;
    return d;
  }
  bool switched_input() const noexcept { return true; }
  double lead = 0.0;  //!< the longest wait of a command in flight seen at a decision [s]
  long pending = 0;   //!< commands in flight seen, summed over the decisions

 private:
  Params p_;
  int u_ = 0;
};

// the product's kinds plus the new one: one alternative
using Controllers = std::variant<control::NoControllerParams, control::PdPwmParams, BangBangParams>;

}  // namespace example

static_assert(control::Controller<example::BangBangController>);
// one mode vocabulary over the product's kinds and the new one
static_assert(modes_consistent<std::variant<control::NoControllerParams, control::OpenLoopParams, control::LocalControllerParams,
                                            control::GlobalControllerParams, control::DualModeControllerParams, control::PdPwmParams,
                                            control::PredictiveControllerParams, example::BangBangParams>>());

// the check refuses a kind that gives another's code a new name (the predictive controller's 5)
struct ClashingParams {
  static constexpr std::array<ModeName, 1> kModes = {ModeName{ControlMode{5}, "bang-bang"}};
};
static_assert(!modes_consistent<std::variant<control::PredictiveControllerParams, ClashingParams>>());
static_assert(modes_consistent<std::variant<control::LocalControllerParams, control::DualModeControllerParams>>());

TEST(NewKind, ABangBangControllerRunsInTheOneLoop) {
  EXPECT_EQ(kind_names<example::Controllers>().back(), "bang-bang");
  const auto params = kind_by_name<example::Controllers>("bang-bang");
  ASSERT_TRUE(params.has_value());
  // the main scenario's world and observer, the new controller in place of dual-mode
  const auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                                    {"controller.epsilon=1.2e-6", "reference.repeat=4"});
  sim::Trace trace;
  sim::TraceRecorder rec(trace);
  sim::Loop<estimation::FullOrderObserver, example::BangBangController, sim::TraceRecorder> loop(
      sc.config, std::get<estimation::FullOrderObserverParams>(sc.config.estimator), std::get<example::BangBangParams>(*params), rec);
  while (loop.step()) {
  }
  ASSERT_EQ(loop.failure().status, Status::Ok);
  const auto& y = *trace.column("y_m");
  const auto& ref = *trace.column("ref_m");
  const auto& mode = *trace.column("mode");
  ASSERT_EQ(y.size(), static_cast<std::size_t>(loop.samples() + 1));
  // it tracks: every set point is reached within a few tenths of a millimetre in the last
  // 0.2 s of its hold, and the mode column carries its code
  long late = 0, near = 0, own = 0;
  for (std::size_t k = 1; k < y.size(); ++k) {
    own += mode[k] == 6.0;  // its own code
    // the sample 0.2 s before the next reference change (or the end)
    const std::size_t k2 = std::min(y.size() - 1, k + 200);
    if (ref[k2] == ref[k] && (k2 + 1 == y.size() || ref[k2 + 1] != ref[k2])) {
      ++late;
      near += std::abs(y[k2] - ref[k2]) < 0.6e-3;
    }
  }
  EXPECT_GT(own, 100);
  EXPECT_GT(late, 10);
  EXPECT_GE(near, late * 9 / 10) << near << " of " << late << " holds end near their set point";
  EXPECT_GT(loop.driver().input_switches(), 20);
  // the commands in flight reached it, none further ahead than the longest valve delay (3.5 ms)
  const auto& ctrl = loop.ecu().controller();
  EXPECT_GT(ctrl.pending, 20);
  EXPECT_GT(ctrl.lead, 1e-3);
  EXPECT_LE(ctrl.lead, sc.config.valves.exhaust_delay + 1e-9);
}
