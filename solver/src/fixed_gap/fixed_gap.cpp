// The fixed-gap evaluation (egm/fixed_gap.hpp): both gears' films at a given
// bushing state, with the EHD fixed point (docs/model.md §9, §11) and the
// thermal fixed point (docs/model.md §10) around it when they are on.
#include "egm/fixed_gap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "egm/ehd.hpp"

namespace egm {

namespace {

// the EHD fixed point's Anderson acceleration (as the march's) and retreats
constexpr int kAndersonDepth = 5;
constexpr double kMaxExtrapolation = 10.0;
constexpr int kRetreats = 6;

using GearFields = std::array<std::vector<double>, 2>;  // one field per gear's gap cells

// Asperity contact over a gear's film cells at its current gap.
ContactField gear_contact(const Design& d, const GearGapResult& G, const ContactLaw& law) {
  const StructuredGrid& SG = G.gap->grid;
  std::vector<char> inc(SG.cells());
  std::vector<double> area(SG.cells());
  for (int c = 0; c < SG.cells(); ++c) {
    inc[c] = G.problem.cell_patch[c] == kFilmCell;
    area[c] = G.problem.film_area(c);
  }
  return contact_field(SG, inc, area, G.problem.h_m, G.problem.u_xi_m_per_s, G.problem.u_eta_m_per_s, law,
                       d.contact.friction_coefficient);
}

// The film area (m^2) of a gear's gap.
double gear_film_area_m2(const GearGapResult& G) {
  double a = 0;
  for (int c = 0; c < G.gap->grid.cells(); ++c)
    if (G.problem.cell_patch[c] == kFilmCell) a += G.problem.film_area(c);
  return a;
}

// One fixed-gap evaluation, filling the caller's result.
class FixedGapEvaluation {
 public:
  FixedGapEvaluation(const Design& d, const OperatingCondition& op, const BushingState& s, double phi_rad,
                     const FixedGapOptions& opt, FixedGapResult& R)
      : d_(d), op_(op), s_(s), phi_rad_(phi_rad), opt_(opt), pair_(d.gears), R_(R) {}

  void run() {
    R_.interfaces = d_.interfaces;
    R_.asymmetric = d_.asymmetric();
    R_.solid_bearing_gap = opt_.solid_bearing_gap;
    R_.ok = true;
    if (opt_.solid_bearing_gap) {
      R_.message = gap_b_error();
      if (!R_.message.empty()) { R_.ok = false; return; }
    }
    law_ = opt_.contact && opt_.film.flow_factors ? design_contact_law(d_) : nullptr;
    set_up_films();
    thermal_fixed_point();
    if (opt_.thermal) thermal_results();
    if (opt_.deformation) deformation_results();
    gear_results();
    combine_gears(R_);
    contact_totals();
  }

 private:
  // Why gap B (the solid bearing's) cannot be evaluated ("" if it can).
  std::string gap_b_error() const {
    if (!d_.asymmetric()) return "gap B (solid bearing) asked of a symmetric machine";
    if (s_.h1_m != s_.h0_m || s_.h2_m != s_.h0_m)
      return "gap B (solid bearing) is a uniform gap: h0, h1 and h2 must be equal";
    if (opt_.deformation && !opt_.deformation->solid_bearing())
      return "gap B (solid bearing): the deformation model has no solid bearing";
    return "";
  }

  // Each gear's gap grid, boundary pressures and film problem at the bushing
  // state; its rigid film thickness kept as the base the deformation adds to.
  void set_up_films() {
    for (int g = 0; g < 2; ++g) {
      GearGapResult& G = R_.gears[g];
      auto gg = std::make_shared<GapGrid>(build_gap_grid(d_, pair_, g, phi_rad_, opt_.grid));
      G.gap = gg;
      const BoundaryPressures bp = boundary_pressures(d_, pair_, *gg, op_);
      G.problem = make_gap_film_problem(d_, pair_, *gg, bp, s_, op_);
      h_base_[g] = G.problem.h_m;
    }
  }

  bool films_ok() const { return R_.gears[0].film.summary.ok() && R_.gears[1].film.summary.ok(); }

  // Films of both gears, with the EHD fixed point when deformation is on:
  // h = h_rigid + h_shape + u(p), u relaxed between iterations; around it,
  // when thermal, the fixed point film <-> temperature (relaxed).
  void thermal_fixed_point() {
    for (int g = 0; g < 2; ++g) u_[g].assign(h_base_[g].size(), 0.0);
    R_.thermal = opt_.thermal;
    R_.thermal_converged = !opt_.thermal;
    const int max_thermal = opt_.thermal ? opt_.max_thermal_iterations : 1;
    for (int tit = 0; tit < max_thermal; ++tit) {
      ehd_fixed_point();
      if (!opt_.thermal) break;
      R_.thermal_iterations = tit + 1;
      if (!films_ok()) break;
      double dT = 0;
      if (!update_temperatures(tit, &dT)) break;
      if (dT <= opt_.thermal_tolerance_k) { R_.thermal_converged = true; break; }
    }
  }

  // The EHD fixed point u <- D(p(u)) by Anderson acceleration (as the
  // march's); a film that fails to solve at a new u sends u half way back to
  // the last u whose films solved, up to kRetreats times. Without
  // deformation: the films at u = 0.
  void ehd_fixed_point() {
    const int max_it = opt_.deformation ? opt_.max_ehd_iterations : 1;
    R_.ehd_iterations = 0;
    R_.ehd_converged = false;
    AndersonAccelerator acc(kAndersonDepth, opt_.ehd_relaxation, kMaxExtrapolation);
    GearFields u_good, u_films;  // the last u whose films solved; the films' u
    int retreats = 0;
    for (int it = 0; it < max_it; ++it) {
      solve_films();
      u_films = u_;
      if (!opt_.deformation) break;
      R_.ehd_iterations = it + 1;
      if (!films_ok()) {
        if (u_good[0].empty() || retreats >= kRetreats) break;
        ++retreats;
        for (int g = 0; g < 2; ++g)
          for (std::size_t c = 0; c < u_[g].size(); ++c) u_[g][c] = 0.5 * (u_[g][c] + u_good[g][c]);
        acc.reset();
        continue;
      }
      Eigen::VectorXd x, f;
      deformation_residual(x, f);
      // converged: the films just solved are those of this u (kept as it is)
      R_.ehd_converged = f.lpNorm<Eigen::Infinity>() <= opt_.ehd_tolerance_m;
      if (R_.ehd_converged) break;
      u_good = u_;
      const Eigen::VectorXd next = acc.next(x, f);
      const std::size_t n0 = u_[0].size();
      for (int g = 0; g < 2; ++g)
        for (std::size_t c = 0; c < u_[g].size(); ++c)
          u_[g][c] = next[static_cast<Eigen::Index>((g == 0 ? 0 : n0) + c)];
    }
    // out of iterations: report (and go on from) the deformation the films were solved at
    u_ = u_films;
  }

  // Both gears' films at h = h_base + u.
  void solve_films() {
    for (int g = 0; g < 2; ++g) {
      GearGapResult& G = R_.gears[g];
      for (std::size_t c = 0; c < u_[g].size(); ++c) G.problem.h_m[c] = h_base_[g][c] + u_[g][c];
      G.film = solve_film(G.problem, opt_.film);
    }
  }

  // The fixed point's iterate x = u and residual f = D(p(u)) - u, both gears
  // stacked (drive first).
  void deformation_residual(Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const GearFields load = face_loads();
    GearFields un;
    const std::array<const GapGrid*, 2> grids{R_.gears[0].gap.get(), R_.gears[1].gap.get()};
    if (opt_.solid_bearing_gap)
      opt_.deformation->displacement_gap_b(d_, pair_, grids, {&load[0], &load[1]}, op_, un);
    else
      opt_.deformation->displacement(d_, pair_, grids, {&load[0], &load[1]}, op_, un);
    const Eigen::Index n0 = static_cast<Eigen::Index>(u_[0].size()), n = n0 + static_cast<Eigen::Index>(u_[1].size());
    x.resize(n);
    f.resize(n);
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u_[g].size(); ++c) {
        const Eigen::Index k = (g == 0 ? 0 : n0) + static_cast<Eigen::Index>(c);
        x[k] = u_[g][c];
        f[k] = un[g][c] - u_[g][c];
      }
  }

  // The faces' load: film pressure plus, where asperities touch, contact pressure.
  GearFields face_loads() const {
    GearFields load;
    for (int g = 0; g < 2; ++g) {
      const GearGapResult& G = R_.gears[g];
      load[g] = G.film.p_pa;
      if (!law_) continue;
      const ContactField cf = gear_contact(d_, G, *law_);
      for (std::size_t c = 0; c < load[g].size() && c < cf.pressure_pa.size(); ++c) load[g][c] += cf.pressure_pa[c];
    }
    return load;
  }

  // The energy equation of each gear's film with the films just solved; the
  // film temperatures move towards its solution (fully the first time,
  // relaxed after). *dT_k: the largest change asked of a film cell. False if
  // a gear's energy equation failed.
  bool update_temperatures(int thermal_iteration, double* dT_k) {
    bool thermal_ok = true;
    for (int g = 0; g < 2; ++g) {
      GearGapResult& G = R_.gears[g];
      const ContactField cf = law_ ? gear_contact(d_, G, *law_) : ContactField{};
      const ThermalProblem tp = make_gap_thermal_problem(d_, op_, G.problem, G.film, opt_.film,
                                                         law_ ? &cf.heat_w_per_m2 : nullptr, opt_.thermal_options);
      G.thermal = solve_film_temperature(tp, opt_.thermal_options);
      if (!G.thermal.ok()) { thermal_ok = false; continue; }
      std::vector<double>& Tc = G.problem.temperature_k_cell;
      if (Tc.empty()) Tc.assign(G.problem.h_m.size(), op_.temperature_k);
      for (std::size_t c = 0; c < Tc.size(); ++c) {
        if (G.problem.cell_patch[c] != kFilmCell) continue;
        const double step = G.thermal.temperature_k[c] - Tc[c];
        *dT_k = std::max(*dT_k, std::abs(step));
        Tc[c] += (thermal_iteration == 0 ? 1.0 : opt_.thermal_relaxation) * step;
      }
    }
    return thermal_ok;
  }

  // Film temperatures and the heat balance of both gears.
  void thermal_results() {
    double area = 0, tsum = 0;
    for (const GearGapResult& G : R_.gears) {
      const ThermalSolution& T = G.thermal;
      if (!T.ok()) {
        R_.ok = false;
        R_.message += "thermal: " + (T.message.empty() ? std::string("not solved") : T.message) + "; ";
        continue;
      }
      R_.max_film_temperature_k = std::max(R_.max_film_temperature_k, T.max_temperature_k);
      const double a = gear_film_area_m2(G);
      area += a;
      tsum += a * T.mean_temperature_k;
      R_.heat_generated_w += T.generated_w();
      R_.heat_convected_w += T.enthalpy_outflow_w + T.squeeze_enthalpy_w;
      R_.heat_to_bushing_w += T.bushing_heat_w;
      R_.heat_to_gears_w += T.gear_heat_w;
    }
    if (area > 0) R_.mean_film_temperature_k = tsum / area;
    const double out = R_.heat_convected_w + R_.heat_to_bushing_w + R_.heat_to_gears_w;
    R_.heat_balance_error = R_.heat_generated_w > 0 ? std::abs(R_.heat_generated_w - out) / R_.heat_generated_w : 0.0;
    if (!R_.thermal_converged) {
      R_.ok = false;
      R_.message += "thermal coupling not converged in " + std::to_string(R_.thermal_iterations) + " iterations; ";
    }
  }

  // The deformation's range over the film cells.
  void deformation_results() {
    R_.max_deformation_m = -1e9;
    R_.min_deformation_m = 1e9;
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u_[g].size(); ++c)
        if (R_.gears[g].problem.cell_patch[c] == kFilmCell) {
          R_.max_deformation_m = std::max(R_.max_deformation_m, u_[g][c]);
          R_.min_deformation_m = std::min(R_.min_deformation_m, u_[g][c]);
        }
    if (!R_.ehd_converged) {
      R_.ok = false;
      R_.message += "EHD coupling not converged in " + std::to_string(R_.ehd_iterations) + " iterations; ";
    }
  }

  // Each gear's metrics, its leakage power refined at the mesh, its contact.
  void gear_results() {
    for (int g = 0; g < 2; ++g) {
      GearGapResult& G = R_.gears[g];
      if (!G.film.summary.ok()) {
        R_.ok = false;
        R_.message += std::string(g == 0 ? "drive" : "driven") + " gear: " + G.film.summary.BriefReport() + "; ";
      }
      summarize_gear_gap(pair_, op_, opt_.film, G);
      refine_leakage_power(d_, pair_, op_, opt_.film, opt_.zoom, G);
      if (law_) G.contact = gear_contact(d_, G, *law_);
    }
  }

  // The asperity contact's force, its point, friction power and area
  // fraction over both gears.
  void contact_totals() {
    double fa = 0, fx = 0, fy = 0, carea = 0, film_area = 0;
    for (const GearGapResult& G : R_.gears) {
      if (G.contact.pressure_pa.empty()) continue;
      const Vec2 pt = G.gap->to_bushing({G.contact.x_m, G.contact.y_m});
      fa += G.contact.force_n;
      fx += G.contact.force_n * pt.x;
      fy += G.contact.force_n * pt.y;
      R_.contact_friction_power_w += G.contact.friction_power_w;
      const StructuredGrid& SG = G.gap->grid;
      for (int c = 0; c < SG.cells(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) film_area += G.problem.film_area(c);
      carea += G.contact.contact_area_fraction * gear_film_area_m2(G);
    }
    R_.contact_force_n = fa;
    if (fa > 0) R_.contact_force_point_m = {fx / fa, fy / fa};
    R_.contact_area_percent = 100 * (film_area > 0 ? carea / film_area : 0);
  }

  const Design& d_;
  const OperatingCondition& op_;
  const BushingState& s_;
  const double phi_rad_;
  const FixedGapOptions& opt_;
  const GearPair pair_;
  FixedGapResult& R_;
  std::unique_ptr<ContactLaw> law_;  // null: no asperity contact
  GearFields h_base_;                // rigid plane + shaping (m)
  GearFields u_;                     // the deformation (m)
};

}  // namespace

FixedGapResult evaluate_fixed_gap(const Design& d, const OperatingCondition& op, const BushingState& s,
                                  double phi, const FixedGapOptions& opt) {
  FixedGapResult R;
  FixedGapEvaluation(d, op, s, phi, opt, R).run();
  return R;
}

}  // namespace egm
