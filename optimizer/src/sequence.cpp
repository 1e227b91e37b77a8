// Sweep kind "sequence" (seed §7.2): legs of outlet pressures marched in
// order, each condition starting from the previous one's final state; the
// table and the picture of h_rel = h0 - h0(first condition of the leg)
// against the outlet pressure (the hysteresis loop), and of h0 against the
// nose pressure for legs that vary it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "egm/input_error.hpp"
#include "logged_points.hpp"
#include "sweep_runs.hpp"

namespace egmopt {

using nlohmann::json;

egm::ModelOptions sequence_options(const SweepStudy& st, const SweepStudy::Leg& leg,
                                   const std::optional<egm::BushingState>& carried) {
  egm::ModelOptions o;
  const bool mixed = st.models.empty() || st.models.front() == "mixed";
  o.film.flow_factors = mixed;
  o.contact = mixed;
  o.film.cavitation = *egm::from_name(egm::kCavitationModels, st.cavitation);
  o.thermal = st.thermal;
  o.steps_per_period = st.steps_per_period;
  o.max_periods = st.max_periods;
  o.periodic_tolerance = st.periodic_tolerance;
  o.initial_gap_m = leg.initial_gap_m;
  if (st.march == "transient") {
    o.quasi_static_start = false;
    o.periodic_solver = egm::ModelOptions::PeriodicSolver::PlainMarch;
  }
  if (carried) o.initial_state = *carried;
  return o;
}

egm::Design sequence_design(const egm::Design& base, const SweepStudy::Leg& leg) {
  egm::Design d = base;
  if (leg.friction_coefficient || leg.breakaway_velocity_m_per_s) {
    if (!d.bushing.friction)
      throw egm::InputError(leg.friction_where + ": the design " + base.source_path +
                            " has no [bushing.friction] table to override (a bearing block needs one)");
    if (leg.friction_coefficient) d.bushing.friction->coefficient = *leg.friction_coefficient;
    if (leg.breakaway_velocity_m_per_s) d.bushing.friction->breakaway_velocity_m_per_s = *leg.breakaway_velocity_m_per_s;
  }
  if (leg.lp_area_m2) {
    d.bushing.balance.lp_area_m2 = *leg.lp_area_m2;
    const double face = d.bushing.outline_m.area();
    if (d.bushing.balance.hp_area_m2 + d.bushing.balance.lp_area_m2 > face)
      throw egm::InputError(leg.lp_area_where + ": HP + LP balance areas exceed the bushing's back face (" +
                            std::to_string(face * 1e6) + " mm^2)");
  }
  return d;
}

std::vector<egm::Result> run_sequence_leg(const SweepStudy& st, const SweepStudy::Leg& leg, const egm::Design& design) {
  std::vector<egm::Result> out;
  std::optional<egm::BushingState> carried;
  egm::Design d = design;
  for (std::size_t k = 0; k < leg.outlet_pressures_pa.size(); ++k) {
    egm::OperatingCondition op = st.op;
    op.outlet_pressure_pa = leg.outlet_pressures_pa[k];
    op.inlet_pressure_pa = leg.inlet_pressure_pa;
    op.speed_rad_per_s = leg.speed_rad_per_s;
    if (!leg.nose_pressure_percent.empty())
      d.bushing.balance.lp_pressure_fraction = leg.nose_pressure_percent[leg.nose_pressure_percent.size() == 1 ? 0 : k] / 100;
    out.push_back(egm::evaluate(d, op, sequence_options(st, leg, carried)));
    if (out.back().status == egm::EvalStatus::Failed) break;
    if (st.carry_state) carried = out.back().snapshot_state;
  }
  return out;
}

namespace {

// A leg marched (run_sequence_leg), its conditions' results into the log's
// JSON; the conditions after a failed one are "skipped".
json leg_json(const SweepStudy& st, const SweepStudy::Leg& leg, const egm::Design& design) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<egm::Result> rs = run_sequence_leg(st, leg, design);
  json conds = json::array();
  bool ok = true;
  for (std::size_t k = 0; k < leg.outlet_pressures_pa.size(); ++k) {
    const double bar = (leg.outlet_pressures_pa[k] - st.op.case_pressure_pa) / 1e5;
    if (k >= rs.size()) {
      conds.push_back({{"pressure_bar", bar}, {"status", "skipped"}, {"message", "an earlier condition of the leg failed"}});
      continue;
    }
    const egm::Result& r = rs[k];
    if (r.status == egm::EvalStatus::Failed) ok = false;
    double fmax = 0;
    for (const egm::StepRecord& s : r.last_period) fmax = std::max(fmax, std::abs(s.friction.force_n));
    const double nose = leg.nose_pressure_percent.empty() ? 100 * design.bushing.balance.lp_pressure_fraction
                        : leg.nose_pressure_percent[leg.nose_pressure_percent.size() == 1 ? 0 : k];
    conds.push_back({{"pressure_bar", bar}, {"nose_pressure_percent", nose}, {"status", egm::to_string(r.status)}, {"message", r.message},
                     {"start_h_um", {r.start_state.h0_m * 1e6, r.start_state.h1_m * 1e6, r.start_state.h2_m * 1e6}},
                     {"h_um", {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6}},
                     {"h_avg_um", r.metrics.gaps[0].h_avg_m * 1e6}, {"h_min_um", r.metrics.gaps[0].h_min_m * 1e6},
                     {"periods", r.periods}, {"periodic_error", r.periodic_error},
                     {"max_friction_n", fmax}, {"total_power_w", r.metrics.gaps[0].total_power_w},
                     {"wall_time_s", r.wall_time_s}});
  }
  return json{{"leg", leg.name}, {"ok", ok}, {"conditions", conds},
              {"wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
}

// The pictures' curves: h_rel against the outlet pressure, rising and falling
// per leg; h0 against the nose pressure for the legs that vary it.
struct SequenceCurves {
  std::vector<egm::img::Series> h_rel, nose;
};

// One condition's row of sequence.csv.
void write_condition_row(std::ofstream& csv, const SweepStudy& st, const SweepStudy::Leg& leg, std::size_t k,
                         const json& c, const std::string& status, bool falling, bool has, double rel) {
  const double bar = c.value("pressure_bar", 0.0);
  csv << leg.name << ',' << k << ',' << (falling ? "falling" : "rising") << ',' << bar << ','
      << leg.speed_rad_per_s * 30 / egm::kPi << ',' << (leg.inlet_pressure_pa - st.op.case_pressure_pa) / 1e5 << ','
      << status << ',' << (c.contains("start_h_um") ? c["start_h_um"][0].get<double>() : std::nan("")) << ',';
  for (int m = 0; m < 3; ++m) csv << (has ? c["h_um"][m].get<double>() : std::nan("")) << ',';
  csv << rel << ',' << c.value("h_avg_um", 0.0) << ',' << c.value("h_min_um", 0.0) << ',' << c.value("periods", 0) << ','
      << c.value("periodic_error", 0.0) << ',' << c.value("max_friction_n", 0.0) << ',' << c.value("total_power_w", 0.0)
      << ',' << c.value("wall_time_s", 0.0) << ',' << c.value("nose_pressure_percent", 0.0) << ",\""
      << c.value("message", std::string()) << "\"\n";
}

// The rows of leg i (j: its logged result) and its points on the curves;
// returns the number of its conditions that failed or were skipped.
int write_leg_rows(std::ofstream& csv, const SweepStudy& st, std::size_t i, const json& j, SequenceCurves& curves) {
  const SweepStudy::Leg& leg = st.legs[i];
  const json conds = j.value("conditions", json::array());
  egm::img::Series up, down;
  up.label = leg.name + " rising";
  down.label = leg.name + " falling";
  up.color = kCurveColours[(2 * i) % 6];
  down.color = kCurveColours[(2 * i + 1) % 6];
  double h_first = std::nan(""), prev_bar = -1e300;
  bool falling = false;
  int failed = 0;
  for (std::size_t k = 0; k < conds.size(); ++k) {
    const json& c = conds[k];
    const std::string status = c.value("status", std::string("failed"));
    if (status == "failed" || status == "skipped") ++failed;
    const double bar = c.value("pressure_bar", 0.0);
    if (k > 0 && bar < prev_bar) falling = true;
    if (k > 0 && bar > prev_bar) falling = false;
    const bool has = c.contains("h_um") && status != "failed";
    const double h0 = has ? c["h_um"][0].get<double>() : std::nan("");
    if (k == 0) h_first = h0;
    const double rel = h0 - h_first;
    write_condition_row(csv, st, leg, k, c, status, falling, has, rel);
    if (has && leg.nose_pressure_percent.size() > 1) {
      std::vector<egm::img::Series>& nose = curves.nose;
      if (nose.empty() || nose.back().label != leg.name) {
        nose.emplace_back();
        nose.back().label = leg.name;
        nose.back().color = kCurveColours[nose.size() % 6];
      }
      nose.back().x.push_back(c.value("nose_pressure_percent", 0.0));
      nose.back().y.push_back(h0);
    }
    if (has && std::isfinite(rel)) {
      // the turning point belongs to both parts, so the loop is closed
      const bool turn_next = k + 1 < conds.size() && conds[k + 1].value("pressure_bar", 0.0) < bar && !falling;
      if (!falling || turn_next) { up.x.push_back(bar); up.y.push_back(rel); }
      if (falling || turn_next) { down.x.push_back(bar); down.y.push_back(rel); }
    }
    prev_bar = bar;
  }
  if (!up.x.empty()) curves.h_rel.push_back(up);
  if (!down.x.empty()) curves.h_rel.push_back(down);
  return failed;
}

void write_plot(const std::string& path, const std::vector<egm::img::Series>& series, const std::string& title,
                const char* xlabel, const char* ylabel) {
  egm::img::PlotOptions po;
  po.title = title;
  po.xlabel = xlabel;
  po.ylabel = ylabel;
  std::string err;
  if (!egm::img::write_line_plot(path, series, po, &err)) throw std::runtime_error(err);
}

}  // namespace

int run_sequence(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  std::vector<egm::Design> designs;
  for (const SweepStudy::Leg& leg : st.legs) designs.push_back(sequence_design(base, leg));  // checks the overrides first
  std::vector<std::string> keys;
  for (const SweepStudy::Leg& leg : st.legs) keys.push_back("leg/" + leg.name);
  auto work = [&](std::size_t i) { return leg_json(st, st.legs[i], designs[i]); };
  auto label = [&](std::size_t i) { return "leg " + st.legs[i].name; };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);

  // CSV and the plot of h_rel = h0 - h0(first condition of the leg) against outlet pressure
  std::ofstream csv(st.out_dir + "/sequence.csv");
  csv << "leg,index,direction,pressure_bar,speed_rpm,inlet_bar,status,start_h0_um,h0_um,h1_um,h2_um,h_rel_um,"
         "h_avg_um,h_min_um,periods,periodic_error,max_friction_n,total_power_w,wall_time_s,nose_pressure_percent,message\n";
  SequenceCurves curves;
  int failed = 0;
  for (std::size_t i = 0; i < st.legs.size(); ++i) failed += write_leg_rows(csv, st, i, done[keys[i]], curves);
  if (!curves.h_rel.empty())
    write_plot(st.out_dir + "/h_rel.png", curves.h_rel, base.name + ": h_rel = h0 - h0(first of leg)",
               "outlet pressure [bar gauge]", "h_rel [um]");
  if (!curves.nose.empty())
    write_plot(st.out_dir + "/h0_vs_nose.png", curves.nose, base.name + ": h0 against nose pressure",
               "LP-area (nose) pressure [% from inlet to outlet]", "h0 [um]");
  out << "wrote " << st.out_dir << "/sequence.csv, h_rel.png" << (curves.nose.empty() ? "" : ", h0_vs_nose.png")
      << ", results.jsonl";
  if (failed) out << " (" << failed << " conditions failed or skipped; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

}  // namespace egmopt
