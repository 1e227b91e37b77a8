// What a full evaluation writes into its folder: summary.json, history.csv
// (every step of every period) and, with results, the gap's fields at the
// last step and over the period (fields.vtk and one map each).
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "egm/io.hpp"

namespace egm::io {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::ofstream open_for_writing(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  return out;
}

void write_history_header(bool asymmetric, std::ostream& csv) {
  csv << "period,shaft_angle_deg,h0_um,h1_um,h2_um,dh0_um_per_s,dh1_um_per_s,dh2_um_per_s,film_force_n,contact_force_n,"
         "face_force_n,balance_force_n,residual,iterations,h_min_um,h_avg_um,h_max_um,gni,drain_leakage_l_per_min,"
         "leakage_power_w,shear_power_w,torque_n_m,contact_friction_power_w,contact_area_percent,cavitated_area_percent,"
         "max_film_temperature_c,mean_film_temperature_c,heat_generated_w,heat_convected_w,heat_to_solids_w,friction_force_n";
  // asymmetric machines: gap B (solid bearing) and the balance of the gears
  if (asymmetric)
    csv << ",hb_um,dhb_um_per_s,film_force_b_n,contact_force_b_n,block_residual,gear_residual,h_min_b_um,h_avg_b_um,"
           "h_max_b_um,drain_leakage_b_l_per_min,leakage_power_b_w,shear_power_b_w,torque_b_n_m,contact_area_b_percent,"
           "max_film_temperature_b_c,mean_film_temperature_b_c";
  csv << ",leakage_power_face_grid_w\n";  // (leakage_power_w: the mesh zones refined, in the last period)
}

// A step's state, the bushing's loads and gap A's measures.
void write_history_row(const StepRecord& s, bool thermal, std::ostream& csv) {
  const GapStep& a = s.gaps[0];
  csv << s.period << ',' << s.phi_deg << ',' << s.h_m[0] * 1e6 << ',' << s.h_m[1] * 1e6 << ',' << s.h_m[2] * 1e6 << ','
      << s.dh_m_per_s[0] * 1e6 << ',' << s.dh_m_per_s[1] * 1e6 << ',' << s.dh_m_per_s[2] * 1e6 << ','
      << s.film.force_n << ',' << s.contact.force_n << ',' << s.face.force_n << ',' << s.balance.force_n << ','
      << s.residual << ',' << s.iterations << ',' << a.h_min_m * 1e6 << ',' << a.h_avg_m * 1e6 << ','
      << a.h_max_m * 1e6 << ',' << a.gni << ',' << a.drain_leakage_m3_per_s * 6e4 << ',' << a.leakage_power_w << ','
      << a.shear_power_w << ',' << a.torque_n_m << ',' << a.contact_friction_power_w << ','
      << a.contact_area_percent << ',' << a.cavitated_area_percent << ','
      << (thermal ? a.max_film_temperature_k - 273.15 : 0.0) << ','
      << (thermal ? a.mean_film_temperature_k - 273.15 : 0.0) << ',' << a.heat_generated_w << ','
      << a.heat_convected_w << ',' << a.heat_to_solids_w << ',' << s.friction.force_n;
}

// An asymmetric machine's gap B and the gears' balance at a step.
void write_history_gap_b(const StepRecord& s, bool thermal, std::ostream& csv) {
  const GapStep& b = s.gaps[1];
  csv << ',' << s.hb_m * 1e6 << ',' << s.dhb_m_per_s * 1e6 << ',' << b.film_force_n << ',' << b.contact_force_n << ','
      << s.block_residual << ',' << s.gear_residual << ',' << b.h_min_m * 1e6 << ',' << b.h_avg_m * 1e6 << ','
      << b.h_max_m * 1e6 << ',' << b.drain_leakage_m3_per_s * 6e4 << ',' << b.leakage_power_w << ','
      << b.shear_power_w << ',' << b.torque_n_m << ',' << b.contact_area_percent << ','
      << (thermal ? b.max_film_temperature_k - 273.15 : 0.0) << ','
      << (thermal ? b.mean_film_temperature_k - 273.15 : 0.0);
}

void write_history(const std::string& path, const ModelOptions& o, const Result& r) {
  std::ofstream csv = open_for_writing(path);
  const bool asymmetric = r.metrics.asymmetric();
  write_history_header(asymmetric, csv);
  for (const StepRecord& s : r.history) {
    write_history_row(s, o.thermal, csv);
    if (asymmetric) write_history_gap_b(s, o.thermal, csv);
    csv << ',' << s.gaps[0].face_grid_leakage_power_w << '\n';
  }
}

// Fields and maps are of results only (a failed march's last snapshot is not
// one); those of an earlier run into the same folder would pass for this
// one's, so they go.
void remove_field_outputs(const std::string& dir) {
  for (const char* f : {"fields.vtk", "h.png", "p.png", "theta.png", "contact.png", "mean_h.png", "mean_p.png",
                        "mean_theta.png", "mean_contact.png", "temperature.png", "mean_temperature.png",
                        "elastic_deformation.png", "thermal_deformation.png"})
    std::filesystem::remove(dir + "/" + f);
}

// The fields of the maps, alive until they are drawn; each gear's cells.
struct EvaluationFields {
  CellField h{"h_um", {}}, p{"p_bar", {}}, th{"theta", {}}, pc{"contact_bar", {}};
  CellField mh{"mean_h_um", {}}, mp{"mean_p_bar", {}}, mth{"mean_theta", {}}, mpc{"mean_contact_bar", {}};
  CellField tf{"temperature_c", {}}, mtf{"mean_temperature_c", {}}, uef{"elastic_deformation_um", {}},
      utf{"thermal_deformation_um", {}};
};

// Gear g's fields at the snapshot step: h, theta, contact on the film cells
// (NaN elsewhere), p everywhere.
void add_snapshot_fields(const Result& r, int g, EvaluationFields& f) {
  const GearGapResult& G = r.snapshot.gears[g];
  const std::size_t n = G.problem.h_m.size();
  std::vector<double> hv(n, kNan), pv(n, kNan), tv(n, kNan), cv(n, kNan);
  for (std::size_t c = 0; c < n; ++c) {
    pv[c] = (G.film.p_pa[c] - kAtmosphere_Pa) / 1e5;
    if (G.problem.cell_patch[c] != kFilmCell) continue;
    hv[c] = G.problem.h_m[c] * 1e6;
    tv[c] = G.film.theta.empty() ? 1.0 : G.film.theta[c];
    cv[c] = r.snapshot_contact_pa[g].empty() ? 0.0 : r.snapshot_contact_pa[g][c] / 1e5;
  }
  f.h.per_gear.push_back(hv);
  f.p.per_gear.push_back(pv);
  f.th.per_gear.push_back(tv);
  f.pc.per_gear.push_back(cv);
}

// Gear g's period-averaged fields (Result::mean_*).
void add_mean_fields(const Result& r, int g, EvaluationFields& f) {
  const std::size_t n = r.snapshot.gears[g].problem.h_m.size();
  std::vector<double> a(n), b(n), e(n), c(n);
  for (std::size_t k = 0; k < n; ++k) {
    a[k] = r.mean_h_m[g][k] * 1e6;
    b[k] = (r.mean_p_pa[g][k] - kAtmosphere_Pa) / 1e5;
    e[k] = r.mean_theta[g][k];
    c[k] = r.mean_contact_pa[g][k] / 1e5;
  }
  f.mh.per_gear.push_back(a);
  f.mp.per_gear.push_back(b);
  f.mth.per_gear.push_back(e);
  f.mpc.per_gear.push_back(c);
}

// Whether a per-gear field of the result is there for both gears' cells.
bool on_both_grids(const Result& r, const std::array<std::vector<double>, 2>& field) {
  return field[0].size() == r.snapshot.gears[0].problem.h_m.size() &&
         field[1].size() == r.snapshot.gears[1].problem.h_m.size();
}

// A field on the film cells (NaN elsewhere) of each gear: scale x the result's.
void add_film_field(const Result& r, const std::array<std::vector<double>, 2>& field, double scale, CellField& f) {
  for (int g = 0; g < 2; ++g) {
    const GearGapResult& G = r.snapshot.gears[g];
    std::vector<double> u(G.problem.h_m.size(), kNan);
    for (std::size_t c = 0; c < u.size(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell) u[c] = field[g][c] * scale;
    f.per_gear.push_back(u);
  }
}

// The film temperature at the snapshot and its period mean (thermal model).
void add_temperature_fields(const Result& r, EvaluationFields& f) {
  for (int g = 0; g < 2; ++g) {
    const GearGapResult& G = r.snapshot.gears[g];
    std::vector<double> tc(G.problem.h_m.size(), kNan), mt(G.problem.h_m.size(), kNan);
    for (std::size_t c = 0; c < tc.size(); ++c) {
      mt[c] = r.mean_temperature_k[g][c] - 273.15;
      if (G.problem.cell_patch[c] == kFilmCell && !G.thermal.temperature_k.empty())
        tc[c] = G.thermal.temperature_k[c] - 273.15;
    }
    f.tf.per_gear.push_back(tc);
    f.mtf.per_gear.push_back(mt);
  }
}

// fields.vtk and a map of each field, the optional ones where the model made them.
void write_field_outputs(const std::string& dir, const Design& d, const ModelOptions& o, const Result& r,
                         const std::vector<const GapGrid*>& grids) {
  EvaluationFields f;
  for (int g = 0; g < 2; ++g) {
    add_snapshot_fields(r, g, f);
    add_mean_fields(r, g, f);
  }
  std::vector<CellField> fields{f.h, f.p, f.th, f.pc, f.mh, f.mp, f.mth, f.mpc};
  std::vector<FieldMap> maps{{dir + "/h.png", &f.h, "film thickness", "h [um]"},
                             {dir + "/p.png", &f.p, "pressure (gauge)", "p [bar]"},
                             {dir + "/theta.png", &f.th, "fluid fraction theta", "theta"},
                             {dir + "/contact.png", &f.pc, "asperity contact pressure", "p_c [bar]"},
                             {dir + "/mean_h.png", &f.mh, "period-averaged film thickness", "h [um]"},
                             {dir + "/mean_p.png", &f.mp, "period-averaged pressure (gauge)", "p [bar]"},
                             {dir + "/mean_theta.png", &f.mth, "period-averaged fluid fraction", "theta"},
                             {dir + "/mean_contact.png", &f.mpc, "period-averaged contact pressure", "p_c [bar]"}};
  if (o.thermal && on_both_grids(r, r.mean_temperature_k)) {
    add_temperature_fields(r, f);
    fields.insert(fields.end(), {f.tf, f.mtf});
    maps.push_back({dir + "/temperature.png", &f.tf, "film temperature", "T [C]"});
    maps.push_back({dir + "/mean_temperature.png", &f.mtf, "period-averaged film temperature", "T [C]"});
  }
  if (on_both_grids(r, r.snapshot_elastic_deformation_m)) {
    add_film_field(r, r.snapshot_elastic_deformation_m, 1e6, f.uef);
    fields.push_back(f.uef);
    maps.push_back({dir + "/elastic_deformation.png", &f.uef, "elastic deformation, bushing + gears (+ opens the gap)",
                    "u [um]"});
  }
  if (on_both_grids(r, r.snapshot_thermal_deformation_m)) {
    add_film_field(r, r.snapshot_thermal_deformation_m, 1e6, f.utf);
    fields.push_back(f.utf);
    maps.push_back({dir + "/thermal_deformation.png", &f.utf, "thermal deformation (+ opens the gap)", "u_T [um]"});
  }
  write_gap_vtk(dir + "/fields.vtk", grids, fields);
  write_field_pngs(d, GearPair(d.gears), grids, maps);
}

}  // namespace

void write_evaluation_outputs(const std::string& dir, const Design& d, const OperatingCondition& op,
                              const ModelOptions& o, const Result& r) {
  open_for_writing(dir + "/summary.json") << evaluation_summary_json(d, op, o, r) << '\n';
  write_history(dir + "/history.csv", o, r);
  if (r.status == EvalStatus::Failed) {
    remove_field_outputs(dir);
    return;
  }
  std::vector<const GapGrid*> grids;
  for (const GearGapResult& G : r.snapshot.gears)
    if (G.gap) grids.push_back(G.gap.get());
  if (grids.size() == 2) write_field_outputs(dir, d, o, r, grids);
}

}  // namespace egm::io
