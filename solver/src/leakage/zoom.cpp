// The zoom: one gear's leakage power with its mesh zones refined level by
// level (egm/zoom.hpp, docs/model.md §7 "The leakage power at the mesh").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "leakage/refinement.hpp"

namespace egm {

bool ZoomOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { if (error) *error = m; return false; };
  if (factor < 2 || factor > 16) return fail("zoom factor: expected an integer in [2, 16]");
  if (margin < 1 || margin > 8) return fail("zoom margin: expected an integer in [1, 8]");
  if (!(min_cell_m > 0)) return fail("zoom min_cell_m: expected a length > 0");
  if (max_levels < 1 || max_levels > 12) return fail("zoom max_levels: expected an integer in [1, 12]");
  if (!(pressure_jump_fraction >= 0 && pressure_jump_fraction < 1))
    return fail("zoom pressure_jump_fraction: expected a value in [0, 1)");
  return true;
}

namespace zoom {

namespace {

double shape_rate(const Design& d, const GearPair& pair, int gear, double wg, double t, double dt) {
  return -wg * (shaping_depth(d, pair, gear, t + 0.5 * dt) - shaping_depth(d, pair, gear, t - 0.5 * dt)) / dt;
}

double refined_correction(const Context& X, const Level& L);

// The fine problem of one zone of level L, solved; returns its terms (with
// its own zones refined) less the level's terms inside the zone.
double zone_correction(const Context& X, const Level& L, const ZoomZone& z) {
  const GapGrid& gg = L.gg;
  const FilmProblem& pr = L.pr;
  const FilmSolution& sol = L.sol;
  const StructuredGrid& G = gg.grid;
  const int nx = G.n_xi(), ny = G.n_eta, f = X.zo.factor, gear = gg.gear;
  const bool per = G.periodic_eta;
  auto row = [&](int j) { return per ? ((j % ny) + ny) % ny : std::clamp(j, 0, ny - 1); };
  const int mi = z.i1 - z.i0 + 1;
  const double t0 = G.eta0 + z.j0 * G.d_eta();
  const StructuredGrid sub = StructuredGrid::polar(G.xi_faces[z.i0], G.xi_faces[z.i1 + 1], mi * f, t0,
                                                   t0 + z.nj * G.d_eta(), z.nj * f, false);
  const GapGrid fg = build_gap_subgrid(X.d, X.pair, gear, gg.phi_rad, sub);
  const StructuredGrid& F = fg.grid;
  // the level's h and dh/dt less the shaping (the rigid plane and the
  // deformation: smooth), interpolated bilinearly; the shaping (steps) exact
  auto smooth = [&](int c, bool rate) {
    const int j = c / nx;
    const double t = G.eta_c(j);
    return rate ? (pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c]) - shape_rate(X.d, X.pair, gear, X.wg, t, G.d_eta())
                : pr.h_m[c] - shaping_depth(X.d, X.pair, gear, t);
  };
  auto interp = [&](bool rate, double r, double t) {
    int i = 0;
    while (i < nx - 2 && G.xi_c(i + 1) <= r) ++i;
    const int i1 = std::min(i + 1, nx - 1);
    const double wr = i1 > i ? (r - G.xi_c(i)) / (G.xi_c(i1) - G.xi_c(i)) : 0.0;  // linear past the end cells
    const double y = (t - G.eta_c(0)) / G.d_eta();
    int ja = static_cast<int>(std::floor(y));
    double wt = y - ja;
    int jb = ja + 1;
    if (per) {
      ja = row(ja);
      jb = row(jb);
    } else if (ny == 1) {
      ja = jb = 0;
      wt = 0;
    } else {  // linear past the end rows
      ja = std::clamp(ja, 0, ny - 2);
      jb = ja + 1;
      wt = y - ja;
    }
    auto at = [&](int ii, int jj) { return smooth(G.index(ii, jj), rate); };
    return (1 - wt) * ((1 - wr) * at(i, ja) + wr * at(i1, ja)) + wt * ((1 - wr) * at(i, jb) + wr * at(i1, jb));
  };
  // the level's pressure at the face of cell a across side s: linear
  // between the centres, the patch's value from the located boundary on; on
  // the level's own domain edge, its Dirichlet value
  auto face_pressure = [&](int a, int s) {
    const int b = G.neighbour(a, s);
    if (b < 0) {
      const double pe = edge_pressure(pr, a, s);
      return std::isnan(pe) ? sol.p_pa[a] : pe;
    }
    const int la = pr.cell_patch[a], lb = pr.cell_patch[b];
    const double pa = sol.p_pa[a], pb = sol.p_pa[b];
    if (la == kFilmCell && lb >= 0) {
      const double fr = gg.boundary_fraction[4 * static_cast<std::size_t>(a) + s];
      return std::isnan(fr) || fr < 0.5 ? pb : pa + 0.5 / fr * (pb - pa);
    }
    if (la >= 0 && lb == kFilmCell) {
      const double fr = gg.boundary_fraction[4 * static_cast<std::size_t>(b) + (s ^ 1)];
      return std::isnan(fr) || fr < 0.5 ? pa : pb + 0.5 / fr * (pa - pb);
    }
    return 0.5 * (pa + pb);
  };
  // a cavity of the level's film on the box's edge: the fine solve's
  // Dirichlet faces there let in full film (theta = 1); counted
  if (!sol.theta.empty())
    for (int jj = 0; jj < z.nj; ++jj)
      for (int i = z.i0; i <= z.i1; ++i) {
        if (jj != 0 && jj != z.nj - 1 && i != z.i0 && i != z.i1) continue;
        const int c = G.index(i, row(z.j0 + jj));
        if (pr.cell_patch[c] == kFilmCell && sol.theta[c] < 1 - 1e-12) ++X.R->cavitated_edge_cells;
      }
  FilmProblem fp;
  fp.grid = &F;
  fp.cell_patch = fg.cell_patch;
  fp.boundary_fraction = fg.boundary_fraction;
  fp.patch_pressure_pa = pr.patch_pressure_pa;
  // The box's edges: the drain and the tips where the box reaches them (its
  // level's edge there is one of them), elsewhere one Dirichlet patch per fine
  // face at the level's pressure, linear along the edge between the level's
  // face midpoints.
  auto virtual_patch = [&](double p) {
    fp.patch_pressure_pa.push_back(p);
    return static_cast<int>(fp.patch_pressure_pa.size()) - 1;
  };
  auto along = [&](int k, auto value_at) {  // fine face k along an edge of f-subdivided level faces
    const int kc = k / f;
    const double u = (k % f + 0.5) / f - 0.5;  // (-0.5, 0.5) from the level face's midpoint
    const double v0 = value_at(kc);
    const double v1 = value_at(u >= 0 ? kc + 1 : kc - 1);
    return v0 + std::abs(u) * (v1 - v0);
  };
  auto real_edge = [&](int patch) { return patch == GapGrid::kDrain || patch == GapGrid::kTip; };
  fp.edge_xi_lo.resize(F.n_eta);
  fp.edge_xi_hi.resize(F.n_eta);
  fp.edge_xi_hi_pressure_pa.assign(F.n_eta, std::numeric_limits<double>::quiet_NaN());
  for (int jf = 0; jf < F.n_eta; ++jf) {
    const int jc = row(z.j0 + jf / f);
    auto row_face = [&](int i, int s) { return [&, i, s](int kc) { return face_pressure(G.index(i, row(z.j0 + kc)), s); }; };
    const int lo_edge = z.i0 == 0 ? pr.edge_xi_lo[jc] : -1;
    fp.edge_xi_lo[jf] = real_edge(lo_edge) ? lo_edge : virtual_patch(along(jf, row_face(z.i0, 0)));
    const int hi_edge = z.i1 == nx - 1 ? pr.edge_xi_hi[jc] : -1;
    if (real_edge(hi_edge)) {
      fp.edge_xi_hi[jf] = hi_edge;
      if (hi_edge == GapGrid::kTip && fp.cell_patch[F.index(F.n_xi() - 1, jf)] == kFilmCell)
        fp.edge_xi_hi_pressure_pa[jf] = tip_pressure(X.pair, X.space_pa, F.eta_c(jf));
    } else {
      fp.edge_xi_hi[jf] = virtual_patch(along(jf, row_face(z.i1, 1)));
    }
  }
  fp.edge_eta_lo.resize(F.n_xi());
  fp.edge_eta_hi.resize(F.n_xi());
  for (int if_ = 0; if_ < F.n_xi(); ++if_) {
    auto col_face = [&](int j, int s) {
      return [&, j, s](int kc) { return face_pressure(G.index(std::clamp(z.i0 + kc, 0, nx - 1), j), s); };
    };
    fp.edge_eta_lo[if_] = virtual_patch(along(if_, col_face(z.j0, 2)));
    fp.edge_eta_hi[if_] = virtual_patch(along(if_, col_face(row(z.j0 + z.nj - 1), 3)));
  }
  const int n = F.cells();
  fp.h_m.resize(n);
  fp.dhdt_m_per_s.resize(n);
  fp.u_xi_m_per_s.assign(n, 0.0);
  fp.u_eta_m_per_s.resize(n);
  const bool thermal = pr.temperature_k_cell.size() == static_cast<std::size_t>(G.cells());
  if (thermal) fp.temperature_k_cell.resize(n);
  for (int jf = 0; jf < F.n_eta; ++jf) {
    const double t = F.eta_c(jf);
    const double hs = shaping_depth(X.d, X.pair, gear, t), rs = shape_rate(X.d, X.pair, gear, X.wg, t, F.d_eta());
    const int jc = row(z.j0 + jf / f);
    for (int if_ = 0; if_ < F.n_xi(); ++if_) {
      const int c = F.index(if_, jf);
      const double r = F.xi_c(if_);
      fp.h_m[c] = interp(false, r, t) + hs;
      fp.dhdt_m_per_s[c] = interp(true, r, t) + rs;
      fp.u_eta_m_per_s[c] = X.wg * r;
      if (thermal) {  // the parent cell's temperature; a patch parent's: its film neighbours' mean
        const int pc = G.index(z.i0 + if_ / f, jc);
        double T = pr.temperature_k_cell[pc];
        if (pr.cell_patch[pc] != kFilmCell) {
          double sum = 0;
          int cnt = 0;
          for (int s = 0; s < 4; ++s) {
            const int nb = G.neighbour(pc, s);
            if (nb >= 0 && pr.cell_patch[nb] == kFilmCell) { sum += pr.temperature_k_cell[nb]; ++cnt; }
          }
          T = cnt ? sum / cnt : pr.temperature_k;
        }
        fp.temperature_k_cell[c] = T;
      }
    }
  }
  fp.fluid = pr.fluid;
  fp.temperature_k = pr.temperature_k;
  fp.sigma1_m = pr.sigma1_m;
  fp.sigma2_m = pr.sigma2_m;
  const FilmSolution fs = solve_film(fp, X.fo);
  if (!fs.summary.ok()) {
    X.R->ok = false;
    X.R->message = "a zone's fine film solve (level " + std::to_string(L.depth + 1) + "): " + fs.summary.BriefReport();
    return 0;
  }
  X.R->fine_cells += fs.summary.unknowns;
  X.R->levels = std::max(X.R->levels, L.depth + 1);
  ++X.R->fine_solves;
  const Level fine{fg, fp, fs, L.depth + 1};
  const double fine_terms = local_power(fp, fs, {}) + refined_correction(X, fine);
  return fine_terms - local_power(pr, sol, zone_mask(G, {z}));
}

// The correction of level L's leakage power terms by its zones' refinement
// (none below the smallest cell or past the deepest level).
double refined_correction(const Context& X, const Level& L) {
  if (!X.R->ok || L.depth >= X.zo.max_levels) return 0;
  const StructuredGrid& G = L.gg.grid;
  std::vector<ZoomZone> zones = find_zones(X, L);
  // each zone refined while its cells (the smaller side of the smallest)
  // stay at least min_cell_m
  zones.erase(std::remove_if(zones.begin(), zones.end(),
                             [&](const ZoomZone& z) {
                               double cell = std::numeric_limits<double>::infinity();
                               for (int i = z.i0; i <= z.i1; ++i)
                                 cell = std::min({cell, G.d_xi(i), G.xi_faces[i] * G.d_eta()});
                               return cell / X.zo.factor < X.zo.min_cell_m;
                             }),
              zones.end());
  if (L.depth == 0) X.R->zones = zones;
  double corr = 0;
  for (const ZoomZone& z : zones) {
    if (G.periodic_eta && 2 * z.nj > G.n_eta) {
      X.R->ok = false;
      X.R->message = "a zone spans " + std::to_string(z.nj) + " of the " + std::to_string(G.n_eta) + " theta rows";
      return 0;
    }
    corr += zone_correction(X, L, z);
    if (!X.R->ok) return 0;
  }
  return corr;
}

}  // namespace

}  // namespace zoom

std::pair<FilmProblem, FilmSolution> kept_for_zoom(const FilmProblem& pr, const FilmSolution& sol) {
  std::pair<FilmProblem, FilmSolution> k;
  FilmProblem& p = k.first;
  p.grid = pr.grid;
  p.edge_xi_lo = pr.edge_xi_lo;
  p.edge_xi_hi = pr.edge_xi_hi;
  p.edge_eta_lo = pr.edge_eta_lo;
  p.edge_eta_hi = pr.edge_eta_hi;
  p.patch_pressure_pa = pr.patch_pressure_pa;
  p.edge_xi_hi_pressure_pa = pr.edge_xi_hi_pressure_pa;
  p.h_m = pr.h_m;
  p.dhdt_m_per_s = pr.dhdt_m_per_s;
  p.fluid = pr.fluid;
  p.temperature_k = pr.temperature_k;
  p.temperature_k_cell = pr.temperature_k_cell;
  p.sigma1_m = pr.sigma1_m;
  p.sigma2_m = pr.sigma2_m;
  FilmSolution& q = k.second;
  q.p_pa = sol.p_pa;
  q.rho_kg_per_m3 = sol.rho_kg_per_m3;
  q.theta = sol.theta;
  q.patch_pressure_flow_w = sol.patch_pressure_flow_w;
  q.face_mass_flow_kg_per_s = sol.face_mass_flow_kg_per_s;
  q.cell_squeeze_mass_kg_per_s = sol.cell_squeeze_mass_kg_per_s;
  q.summary = sol.summary;
  return k;
}

ZoomResult zoom_leakage_power(const Design& d, const GearPair& pair, const GapGrid& gg, const FilmProblem& pr,
                              const FilmSolution& sol, const FilmOptions& fo, double omega, const ZoomOptions& zo) {
  const auto t_start = std::chrono::steady_clock::now();
  ZoomResult R;
  std::string err;
  if (!zo.IsValid(&err)) { R.message = err; return R; }
  const StructuredGrid& G = gg.grid;
  if (pr.cell_patch.empty()) {  // kept by kept_for_zoom: the labels and boundaries are the gap grid's
    FilmProblem full = pr;
    full.cell_patch = gg.cell_patch;
    full.boundary_fraction = gg.boundary_fraction;
    return zoom_leakage_power(d, pair, gg, full, sol, fo, omega, zo);
  }
  if (pr.grid != &gg.grid || sol.face_mass_flow_kg_per_s.size() != 4 * static_cast<std::size_t>(G.cells()) ||
      sol.p_pa.size() != static_cast<std::size_t>(G.cells())) {
    R.message = "the face grid's film has no solution on this grid";
    return R;
  }
  double total = 0;
  for (double v : sol.patch_pressure_flow_w) total -= v;
  R.face_grid_leakage_power_w = R.leakage_power_w = total;
  if (!zo.enabled) { R.ok = true; return R; }
  if (fo.cavitation == CavitationModel::SwiftStieber) {
    // its clamped cells are Dirichlet cells in the last solve but film cells
    // in the problem: the local terms would not sum to the boundary sum
    R.message = "not with Swift-Stieber cavitation (use jfo or none)";
    return R;
  }
  R.ok = true;
  double p_lo = std::numeric_limits<double>::infinity(), p_hi = -p_lo;
  for (std::size_t k = 0; k < gg.patches.size(); ++k) {
    p_lo = std::min(p_lo, pr.patch_pressure_pa[k]);
    p_hi = std::max(p_hi, pr.patch_pressure_pa[k]);
  }
  zoom::Context X{d, pair, fo, zo, pair.angular_velocity(gg.gear, omega), zo.pressure_jump_fraction * (p_hi - p_lo), {}, &R};
  X.space_pa.resize(gg.teeth);
  for (int k = 0; k < gg.teeth; ++k) X.space_pa[k] = pr.patch_pressure_pa[gg.space_patch(k)];
  const double corr = zoom::refined_correction(X, zoom::Level{gg, pr, sol, 0});
  if (R.ok) R.leakage_power_w = total + corr;
  else R.leakage_power_w = total;
  R.correction_w = R.ok ? corr : 0;
  R.wall_time_in_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return R;
}

}  // namespace egm
