// Sweep kind "load_support": the load a uniform gap carries, by the fluid and
// by the asperities, over log-spaced gaps x roughnesses at one shaft angle
// (fixed-gap evaluations).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "egm/fixed_gap.hpp"
#include "logged_points.hpp"
#include "sweep_runs.hpp"

namespace egmopt {

using nlohmann::json;

namespace {

struct GapPoint {
  double rq, h;  // composite RMS roughness and uniform gap, m
};

std::string key_of(double rq, double h) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6e/%.6e", rq, h);
  return b;
}

// Every roughness x st.points log-spaced gaps.
std::vector<GapPoint> gap_points(const SweepStudy& st) {
  std::vector<GapPoint> pts;
  for (double rq : st.rq_m)
    for (int k = 0; k < st.points; ++k)
      pts.push_back({rq, st.gap_min_m * std::pow(st.gap_max_m / st.gap_min_m, k / double(st.points - 1))});
  return pts;
}

// One point: the fixed-gap evaluation of the design with the point's
// roughness and gap, its loads into the log's JSON.
json load_support_point(const SweepStudy& st, const egm::Design& base, const GapPoint p) {
  egm::Design d = base;
  d.gears.roughness_rq_m = 0.6 * p.rq;   // sqrt(0.6^2 + 0.8^2) = 1
  d.bushing.roughness_rq_m = 0.8 * p.rq;
  egm::BushingState s;
  s.h0_m = s.h1_m = s.h2_m = p.h;
  const egm::FixedGapResult r = egm::evaluate_fixed_gap(d, st.op, s, st.angle_rad, egm::FixedGapOptions{});
  return json{{"rq_m", p.rq}, {"gap_m", p.h}, {"ok", r.ok}, {"message", r.message},
              {"fluid_force_n", r.film_force_n}, {"contact_force_n", r.contact_force_n},
              {"contact_area_percent", r.contact_area_percent}};
}

// The curves of one roughness: the fluid's and the asperities' force, and the
// asperities' share.
struct RoughnessCurves {
  egm::img::Series fluid, contact, share;
};

RoughnessCurves roughness_curves(double rq, int ci) {
  RoughnessCurves c;
  char lab[64];
  std::snprintf(lab, sizeof lab, "fluid, Rq %.1f um", rq * 1e6);
  c.fluid.label = lab;
  std::snprintf(lab, sizeof lab, "asperities, Rq %.1f um", rq * 1e6);
  c.contact.label = lab;
  std::snprintf(lab, sizeof lab, "Rq %.1f um", rq * 1e6);
  c.share.label = lab;
  c.fluid.color = kCurveColours[(2 * ci) % 6];
  c.contact.color = kCurveColours[(2 * ci + 1) % 6];
  c.share.color = kCurveColours[(2 * ci + 1) % 6];
  c.fluid.markers = false;
  return c;
}

// load_support.csv, one row per point, and the curves; returns the number of
// failed points.
int write_load_support_csv(const SweepStudy& st, const std::vector<GapPoint>& pts, std::map<std::string, json>& done,
                           std::vector<egm::img::Series>& forces, std::vector<egm::img::Series>& shares) {
  std::ofstream csv(st.out_dir + "/load_support.csv");
  csv << "roughness_rq_um,gap_um,h_over_sigma,fluid_force_n,contact_force_n,total_force_n,contact_share,contact_area_percent,ok,message\n";
  int failed = 0, ci = 0;
  for (double rq : st.rq_m) {
    RoughnessCurves c = roughness_curves(rq, ci++);
    for (const GapPoint& p : pts) {
      if (p.rq != rq) continue;
      const json& j = done[key_of(p.rq, p.h)];
      const bool ok = j.value("ok", false);
      const double ff = j.value("fluid_force_n", 0.0), cf = j.value("contact_force_n", 0.0);
      if (!ok) ++failed;
      csv << rq * 1e6 << ',' << p.h * 1e6 << ',' << p.h / rq << ',' << ff << ',' << cf << ',' << ff + cf << ','
          << (ff + cf > 0 ? cf / (ff + cf) : 0) << ',' << j.value("contact_area_percent", 0.0) << ',' << ok << ",\""
          << j.value("message", std::string()) << "\"\n";
      if (!ok) continue;
      c.fluid.x.push_back(p.h * 1e6); c.fluid.y.push_back(ff);
      if (cf >= 1.0) { c.contact.x.push_back(p.h * 1e6); c.contact.y.push_back(cf); }  // a log axis: below 1 N left out
      c.share.x.push_back(p.h * 1e6); c.share.y.push_back(ff + cf > 0 ? 100 * cf / (ff + cf) : 0);
    }
    forces.push_back(c.fluid);
    forces.push_back(c.contact);
    shares.push_back(c.share);
  }
  return failed;
}

// load_support.png (the forces, log-log) and contact_share.png.
void write_load_support_plots(const SweepStudy& st, const egm::Design& base, const std::vector<egm::img::Series>& forces,
                              const std::vector<egm::img::Series>& shares) {
  char cond[96];
  std::snprintf(cond, sizeof cond, "%s %.0f bar %.0f rpm", base.name.c_str(),
                (st.op.outlet_pressure_pa - egm::kAtmosphere_Pa) / 1e5, st.op.speed_rad_per_s * 30 / egm::kPi);
  egm::img::PlotOptions po;
  po.title = std::string("Load support: ") + cond;
  po.xlabel = "uniform gap h [um]";
  po.ylabel = "force on the bushing [N]";
  po.log_x = true;
  po.log_y = true;
  std::string err;
  if (!egm::img::write_line_plot(st.out_dir + "/load_support.png", forces, po, &err)) throw std::runtime_error(err);
  po.title = std::string("Asperity share: ") + cond;
  po.ylabel = "asperity share of the total load [%]";
  po.log_y = false;
  if (!egm::img::write_line_plot(st.out_dir + "/contact_share.png", shares, po, &err)) throw std::runtime_error(err);
}

}  // namespace

int run_load_support(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  const std::vector<GapPoint> pts = gap_points(st);
  std::vector<std::string> keys;
  for (const GapPoint& p : pts) keys.push_back(key_of(p.rq, p.h));
  auto work = [&](std::size_t i) { return load_support_point(st, base, pts[i]); };
  auto label = [&](std::size_t i) {
    char b[64];
    std::snprintf(b, sizeof b, "Rq %.2f um, h %.3f um", pts[i].rq * 1e6, pts[i].h * 1e6);
    return std::string(b);
  };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);

  // Table, CSV and plot from everything in the log.
  std::vector<egm::img::Series> forces, shares;
  const int failed = write_load_support_csv(st, pts, done, forces, shares);
  write_load_support_plots(st, base, forces, shares);
  out << "wrote " << st.out_dir << "/load_support.csv, load_support.png, contact_share.png, results.jsonl";
  if (failed) out << " (" << failed << " points failed; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

}  // namespace egmopt
