// SPDX-License-Identifier: Apache-2.0
// Adding a controller kind (docs/architecture.md, "How to add a controller"): a bang-bang
// controller with hysteresis, written here as a user would write it in its own header, with its
// schema as its own schema file would hold it. It meets the Controller concept, names itself for
// scenario files, is read, refused and written by the product's generic reader and writer, runs
// in the one loop with every estimator, and its variant of kinds finds it by name. Used only by
// this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>
#include <string_view>
#include <variant>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/sim/loop.hpp"
#include "io/controller_kinds.hpp"
#include "io/kind_schema.hpp"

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

// its schema file (src/io/kinds/bang_bang.hpp in the product): the keys it has, read and written
namespace epclutch::io::schema {
template <>
struct KindSchema<example::BangBangParams> {
  using P = example::BangBangParams;
  static std::span<const NumberKey<P>> numbers() {
    static const NumberKey<P> keys[] = {
        {"band_m", [](P& p) -> double& { return p.band; }, detail::kPositive, "m", "half width of the hysteresis"}};
    return keys;
  }
  static std::vector<const KeyBlock*> blocks() {
    static const KeyBlock b{"the bang-bang controller", rows(numbers())};
    return {&b};
  }
  static void read(detail::Reader& r, Scenario&, P& p) { schema::read(r, numbers(), p); }
  static void write(const Lines& w, const WriteContext&, const P& p) { schema::write(w.o, numbers(), p); }
};
}  // namespace epclutch::io::schema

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

namespace {

//! The [controller] table of `text` read by the product's generic reader over the example's kinds.
example::Controllers read_example(const std::string& text, io::Scenario& s) {
  const toml::table doc = io::detail::parse_toml(text, "bang.toml");
  io::detail::Context ctx;
  ctx.file = "bang.toml";
  io::detail::Reader root(doc, "", ctx);
  static const auto blocks = io::schema::blocks_of<example::Controllers>();
  return io::schema::read_kind<example::Controllers>(*root.table("controller"), s, blocks);
}

std::string write_example(const example::Controllers& c, const io::Scenario& s) {
  std::ostringstream o;
  const io::schema::Lines w{o};
  o << "[controller]\n";
  w.ks("kind", kind_name(c));
  io::schema::write_kind(w, io::schema::WriteContext{s, ""}, c);
  return o.str();
}

}  // namespace

TEST(NewKind, ABangBangControllerIsReadRunAndWrittenByTheProductsReaderLoopAndWriter) {
  auto sc = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch6-observer-dual-mode.toml",
                               {"controller.epsilon=1.2e-6", "reference.repeat=2"});
  // read: its key, its range, the keys of the other kinds refused by name, unknown keys refused
  const auto c = read_example("[controller]\nkind = \"bang-bang\"\nband_m = 0.4e-3\n", sc);
  ASSERT_TRUE(std::holds_alternative<example::BangBangParams>(c));
  EXPECT_EQ(std::get<example::BangBangParams>(c).band, 0.4e-3);
  EXPECT_EQ(std::get<example::BangBangParams>(read_example("[controller]\nkind = \"bang-bang\"\n", sc)).band, 0.3e-3);
  auto error = [&](const std::string& table) {
    try {
      read_example("[controller]\n" + table, sc);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("kind = \"bang-bang\"\nband_m = -1e-3\n").find("controller.band_m: must be > 0"), std::string::npos)
      << error("kind = \"bang-bang\"\nband_m = -1e-3\n");
  const std::string other = error("kind = \"bang-bang\"\ndeadband_m = 1e-3\n");
  EXPECT_NE(other.find("bang.toml:3"), std::string::npos) << other;
  EXPECT_NE(other.find("controller.deadband_m: applies only to kind = \"pd-pwm\" (this table's kind is \"bang-bang\")"), std::string::npos) << other;
  EXPECT_NE(error("kind = \"pd-pwm\"\nband_m = 1e-3\n").find("applies only to kind = \"bang-bang\""), std::string::npos);
  EXPECT_NE(error("kind = \"bang-bang\"\nbandm = 1e-3\n").find("controller.bandm: unknown key"), std::string::npos);
  EXPECT_NE(error("band_m = 1e-3\n").find("controller.kind: required: one of \"none\", \"pd-pwm\", \"bang-bang\""), std::string::npos)
      << error("band_m = 1e-3\n");
  // switching a pd-pwm table to bang-bang drops the pd-pwm keys, keeps its own
  toml::table t = io::detail::parse_toml("kp = 1.0\ndeadband_m = 1e-3\nband_m = 2e-4\n", "t.toml");
  const auto dropped = io::schema::drop_other_kinds(t, "controller", io::schema::blocks_of<example::Controllers>(), "bang-bang", {});
  EXPECT_EQ(dropped, (std::vector<std::string>{"deadband_m", "kp"}));
  EXPECT_TRUE(t.contains("band_m"));

  // run in the loop
  sim::Trace trace;
  sim::TraceRecorder rec(trace);
  sim::Loop<estimation::FullOrderObserver, example::BangBangController, sim::TraceRecorder> loop(
      sc.config, std::get<estimation::FullOrderObserverParams>(sc.config.estimator), std::get<example::BangBangParams>(c), rec);
  while (loop.step()) {
  }
  ASSERT_EQ(loop.failure().status, Status::Ok);
  EXPECT_GT(loop.driver().input_switches(), 10);

  // written: its keys only, read back the same
  const std::string text = write_example(c, sc);
  EXPECT_EQ(text, "[controller]\nkind = \"bang-bang\"\nband_m = 4e-04\n");
  EXPECT_EQ(std::get<example::BangBangParams>(read_example(text, sc)).band, 0.4e-3);
  // and a product kind among them the same way
  const std::string pd = write_example(read_example("[controller]\nkind = \"pd-pwm\"\ndeadband_m = 5e-4\n", sc), sc);
  EXPECT_NE(pd.find("deadband_m = 5e-04"), std::string::npos) << pd;
  EXPECT_EQ(write_example(read_example(pd, sc), sc), pd);

  // `epclutch keys` of the kinds: its key with its kind, the shared deadband with pd-pwm's
  std::ostringstream md;
  io::schema::kind_table_markdown<example::Controllers>(md, "controller", io::schema::blocks_of<example::Controllers>());
  EXPECT_NE(md.str().find("| `band_m` | bang-bang | number [m], > 0 | `3e-04` | half width of the hysteresis |"), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("| `deadband_m` | pd-pwm |"), std::string::npos) << md.str();
}
