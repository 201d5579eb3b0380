// SPDX-License-Identifier: Apache-2.0
// steps.csv of simulate and replay: every reference step with the requirement's verdict.
#include <charconv>
#include <string>

#include "epclutch/io/output.hpp"

namespace epclutch::io {

namespace {
void number(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}
}  // namespace

std::string steps_csv(const std::vector<sim::StepResponse>& steps) {
  std::string out =
      "t_start_s,from_m,to_m,in_zone,judged,reach_time_s,required_reach_time_s,steady_state_error_m,band_m,overshoot_m,"
      "valve_openings,max_abs_pressure_error_pa,meets,failed\n";
  for (const auto& st : steps) {
    number(out, st.t_start);
    out += ',';
    number(out, st.from);
    out += ',';
    number(out, st.ref);
    out += st.in_zone ? ",1," : ",0,";
    out += st.judged ? "1," : "0,";
    if (st.reached) number(out, st.reach_time);  // empty: never reached
    out += ',';
    number(out, st.required_reach_time);
    out += ',';
    number(out, st.steady_error);
    out += ',';
    number(out, st.tolerance);
    out += ',';
    number(out, st.overshoot);
    out += ',';
    if (st.openings >= 0) out += std::to_string(st.openings);
    out += ',';
    if (st.pressure_error >= 0.0) number(out, st.pressure_error);
    out += st.meets() ? ",1," : ",0,";
    if (!st.meets()) out += st.failed;
    out += '\n';
  }
  return out;
}

}  // namespace epclutch::io
