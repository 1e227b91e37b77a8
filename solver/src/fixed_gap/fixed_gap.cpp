#include "egm/fixed_gap.hpp"

#include "egm/ehd.hpp"

#include <cmath>
#include <memory>
#include <limits>

namespace egm {

namespace {
// the EHD fixed point's Anderson acceleration (as the march's) and retreats
constexpr int kAndersonDepth = 5;
constexpr double kMaxExtrapolation = 10.0;
constexpr int kRetreats = 6;
}  // namespace

namespace {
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
}  // namespace

FixedGapResult evaluate_fixed_gap(const Design& d, const OperatingCondition& op, const BushingState& s,
                                  double phi, const FixedGapOptions& opt) {
  const GearPair pair(d.gears);
  FixedGapResult R;
  R.interfaces = d.interfaces;
  R.asymmetric = d.asymmetric();
  R.solid_bearing_gap = opt.solid_bearing_gap;
  R.ok = true;
  if (opt.solid_bearing_gap) {
    if (!d.asymmetric()) {
      R.ok = false;
      R.message = "gap B (solid bearing) asked of a symmetric machine";
      return R;
    }
    if (s.h1_m != s.h0_m || s.h2_m != s.h0_m) {
      R.ok = false;
      R.message = "gap B (solid bearing) is a uniform gap: h0, h1 and h2 must be equal";
      return R;
    }
    if (opt.deformation && !opt.deformation->solid_bearing()) {
      R.ok = false;
      R.message = "gap B (solid bearing): the deformation model has no solid bearing";
      return R;
    }
  }
  const std::unique_ptr<ContactLaw> law = opt.contact && opt.film.flow_factors ? design_contact_law(d) : nullptr;
  std::array<std::vector<double>, 2> h_base;
  for (int g = 0; g < 2; ++g) {
    GearGapResult& G = R.gears[g];
    auto gg = std::make_shared<GapGrid>(build_gap_grid(d, pair, g, phi, opt.grid));
    G.gap = gg;
    const BoundaryPressures bp = boundary_pressures(d, pair, *gg, op);
    G.problem = make_gap_film_problem(d, pair, *gg, bp, s, op);
    h_base[g] = G.problem.h_m;
  }
  // Films of both gears, with the EHD fixed point when deformation is on:
  // h = h_rigid + h_shape + u(p), u relaxed between iterations; around it,
  // when thermal, the fixed point film <-> temperature (relaxed).
  std::array<std::vector<double>, 2> u;
  for (int g = 0; g < 2; ++g) u[g].assign(h_base[g].size(), 0.0);
  const int max_it = opt.deformation ? opt.max_ehd_iterations : 1;
  R.thermal = opt.thermal;
  R.thermal_converged = !opt.thermal;
  const int max_thermal = opt.thermal ? opt.max_thermal_iterations : 1;
  for (int tit = 0; tit < max_thermal; ++tit) {
  R.ehd_iterations = 0;
  R.ehd_converged = false;
  // the EHD fixed point u <- D(p(u)) by Anderson acceleration (as the
  // march's); a film that fails to solve at a new u sends u half way back to
  // the last u whose films solved, up to kRetreats times
  AndersonAccelerator acc(kAndersonDepth, opt.ehd_relaxation, kMaxExtrapolation);
  std::array<std::vector<double>, 2> u_good, u_films;  // the last u whose films solved; the films' u
  int retreats = 0;
  for (int it = 0; it < max_it; ++it) {
    for (int g = 0; g < 2; ++g) {
      GearGapResult& G = R.gears[g];
      for (std::size_t c = 0; c < u[g].size(); ++c) G.problem.h_m[c] = h_base[g][c] + u[g][c];
      G.film = solve_film(G.problem, opt.film);
    }
    u_films = u;
    if (!opt.deformation) break;
    R.ehd_iterations = it + 1;
    if (!R.gears[0].film.summary.ok() || !R.gears[1].film.summary.ok()) {
      if (u_good[0].empty() || retreats >= kRetreats) break;
      ++retreats;
      for (int g = 0; g < 2; ++g)
        for (std::size_t c = 0; c < u[g].size(); ++c) u[g][c] = 0.5 * (u[g][c] + u_good[g][c]);
      acc.reset();
      continue;
    }
    // the faces' load: film pressure plus, where asperities touch, contact pressure
    std::array<std::vector<double>, 2> load, un;
    for (int g = 0; g < 2; ++g) {
      const GearGapResult& G = R.gears[g];
      load[g] = G.film.p_pa;
      if (!law) continue;
      const ContactField cf = gear_contact(d, G, *law);
      for (std::size_t c = 0; c < load[g].size() && c < cf.pressure_pa.size(); ++c) load[g][c] += cf.pressure_pa[c];
    }
    if (opt.solid_bearing_gap)
      opt.deformation->displacement_gap_b(d, pair, {R.gears[0].gap.get(), R.gears[1].gap.get()}, {&load[0], &load[1]},
                                          op, un);
    else
      opt.deformation->displacement(d, pair, {R.gears[0].gap.get(), R.gears[1].gap.get()}, {&load[0], &load[1]}, op,
                                    un);
    const Eigen::Index n0 = static_cast<Eigen::Index>(u[0].size()), n = n0 + static_cast<Eigen::Index>(u[1].size());
    Eigen::VectorXd x(n), f(n);
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u[g].size(); ++c) {
        const Eigen::Index k = (g == 0 ? 0 : n0) + static_cast<Eigen::Index>(c);
        x[k] = u[g][c];
        f[k] = un[g][c] - u[g][c];
      }
    // converged: the films just solved are those of this u (kept as it is)
    R.ehd_converged = f.lpNorm<Eigen::Infinity>() <= opt.ehd_tolerance_m;
    if (R.ehd_converged) break;
    u_good = u;
    const Eigen::VectorXd next = acc.next(x, f);
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u[g].size(); ++c) u[g][c] = next[(g == 0 ? 0 : n0) + static_cast<Eigen::Index>(c)];
  }
  // out of iterations: report (and go on from) the deformation the films were solved at
  u = u_films;
  if (!opt.thermal) break;
  R.thermal_iterations = tit + 1;
  if (!R.gears[0].film.summary.ok() || !R.gears[1].film.summary.ok()) break;
  // energy equation of each gear's film with the films just solved
  double dT = 0;
  bool thermal_ok = true;
  for (int g = 0; g < 2; ++g) {
    GearGapResult& G = R.gears[g];
    const ContactField cf = law ? gear_contact(d, G, *law) : ContactField{};
    const ThermalProblem tp = make_gap_thermal_problem(d, op, G.problem, G.film, opt.film,
                                                       law ? &cf.heat_w_per_m2 : nullptr, opt.thermal_options);
    G.thermal = solve_film_temperature(tp, opt.thermal_options);
    if (!G.thermal.ok()) { thermal_ok = false; continue; }
    std::vector<double>& Tc = G.problem.temperature_k_cell;
    if (Tc.empty()) Tc.assign(G.problem.h_m.size(), op.temperature_k);
    for (std::size_t c = 0; c < Tc.size(); ++c) {
      if (G.problem.cell_patch[c] != kFilmCell) continue;
      const double step = G.thermal.temperature_k[c] - Tc[c];
      dT = std::max(dT, std::abs(step));
      Tc[c] += (tit == 0 ? 1.0 : opt.thermal_relaxation) * step;
    }
  }
  if (!thermal_ok) break;
  if (dT <= opt.thermal_tolerance_k) { R.thermal_converged = true; break; }
  }
  if (opt.thermal) {
    double area = 0, tsum = 0;
    for (const GearGapResult& G : R.gears) {
      const ThermalSolution& T = G.thermal;
      if (!T.ok()) {
        R.ok = false;
        R.message += "thermal: " + (T.message.empty() ? std::string("not solved") : T.message) + "; ";
        continue;
      }
      R.max_film_temperature_k = std::max(R.max_film_temperature_k, T.max_temperature_k);
      double a = 0;
      for (int c = 0; c < G.gap->grid.cells(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) a += G.problem.film_area(c);
      area += a;
      tsum += a * T.mean_temperature_k;
      R.heat_generated_w += T.generated_w();
      R.heat_convected_w += T.enthalpy_outflow_w + T.squeeze_enthalpy_w;
      R.heat_to_bushing_w += T.bushing_heat_w;
      R.heat_to_gears_w += T.gear_heat_w;
    }
    if (area > 0) R.mean_film_temperature_k = tsum / area;
    const double out = R.heat_convected_w + R.heat_to_bushing_w + R.heat_to_gears_w;
    R.heat_balance_error = R.heat_generated_w > 0 ? std::abs(R.heat_generated_w - out) / R.heat_generated_w : 0.0;
    if (!R.thermal_converged) {
      R.ok = false;
      R.message += "thermal coupling not converged in " + std::to_string(R.thermal_iterations) + " iterations; ";
    }
  }
  if (opt.deformation) {
    R.max_deformation_m = -1e9;
    R.min_deformation_m = 1e9;
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u[g].size(); ++c)
        if (R.gears[g].problem.cell_patch[c] == kFilmCell) {
          R.max_deformation_m = std::max(R.max_deformation_m, u[g][c]);
          R.min_deformation_m = std::min(R.min_deformation_m, u[g][c]);
        }
    if (!R.ehd_converged) {
      R.ok = false;
      R.message += "EHD coupling not converged in " + std::to_string(R.ehd_iterations) + " iterations; ";
    }
  }
  for (int g = 0; g < 2; ++g) {
    GearGapResult& G = R.gears[g];
    if (!G.film.summary.ok()) {
      R.ok = false;
      R.message += std::string(g == 0 ? "drive" : "driven") + " gear: " + G.film.summary.BriefReport() + "; ";
    }
    summarize_gear_gap(pair, op, opt.film, G);
    refine_leakage_power(d, pair, op, opt.film, opt.zoom, G);
    if (law) G.contact = gear_contact(d, G, *law);
  }
  combine_gears(R);
  double fa = 0, fx = 0, fy = 0, carea = 0, film_area = 0;
  for (const GearGapResult& G : R.gears) {
    if (G.contact.pressure_pa.empty()) continue;
    const Vec2 pt = G.gap->to_bushing({G.contact.x_m, G.contact.y_m});
    fa += G.contact.force_n;
    fx += G.contact.force_n * pt.x;
    fy += G.contact.force_n * pt.y;
    R.contact_friction_power_w += G.contact.friction_power_w;
    const StructuredGrid& SG = G.gap->grid;
    for (int c = 0; c < SG.cells(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell) film_area += G.problem.film_area(c);
    carea += G.contact.contact_area_fraction * [&] {
      double a = 0;
      for (int c = 0; c < SG.cells(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) a += G.problem.film_area(c);
      return a;
    }();
  }
  R.contact_force_n = fa;
  if (fa > 0) R.contact_force_point_m = {fx / fa, fy / fa};
  R.contact_area_fraction = film_area > 0 ? carea / film_area : 0;
  return R;
}

}  // namespace egm
