// A zone's fine film problem (leakage/refinement.hpp, docs/model.md §7 "The
// leakage power at the mesh"): a submodel of its level on a grid `factor`
// times finer, with the level's solution on the box's edges.
#include <algorithm>
#include <cmath>
#include <limits>

#include "leakage/refinement.hpp"

namespace egm::zoom {

namespace {

double shape_rate(const Design& d, const GearPair& pair, int gear, double wg, double t, double dt) {
  return -wg * (shaping_depth(d, pair, gear, t + 0.5 * dt) - shaping_depth(d, pair, gear, t - 0.5 * dt)) / dt;
}

// Row j of a level's grid: wrapped if periodic, else clamped to its rows.
int level_row(const StructuredGrid& G, int j) {
  const int ny = G.n_eta;
  return G.periodic_eta ? ((j % ny) + ny) % ny : std::clamp(j, 0, ny - 1);
}

// The fine problem of zone z of level L on the zone's gap grid: its edges
// (the level's drain and tips where the box reaches them, else the level's
// pressures), its fields (h and dh/dt, surface speed, temperatures) and the
// level's fluid and roughness.
class ZoneProblem {
 public:
  ZoneProblem(const Context& X, const Level& L, const ZoomZone& z, const GapGrid& fine_gap)
      : X_(X), z_(z), gg_(L.gg), pr_(L.pr), sol_(L.sol), G_(L.gg.grid), fg_(fine_gap), F_(fine_gap.grid),
        nx_(G_.n_xi()), ny_(G_.n_eta), f_(X.zo.factor), gear_(L.gg.gear), periodic_(G_.periodic_eta) {}

  FilmProblem build() const {
    FilmProblem fp;
    fp.grid = &F_;
    fp.cell_patch = fg_.cell_patch;
    fp.boundary_fraction = fg_.boundary_fraction;
    fp.patch_pressure_pa = pr_.patch_pressure_pa;
    radial_edges(fp);
    angular_edges(fp);
    fields(fp);
    fp.fluid = pr_.fluid;
    fp.temperature_k = pr_.temperature_k;
    fp.sigma1_m = pr_.sigma1_m;
    fp.sigma2_m = pr_.sigma2_m;
    return fp;
  }

 private:
  int row(int j) const { return level_row(G_, j); }

  // The box's edges: the drain and the tips where the box reaches them (its
  // level's edge there is one of them), elsewhere one Dirichlet patch per fine
  // face at the level's pressure, linear along the edge between the level's
  // face midpoints.
  static int virtual_patch(FilmProblem& fp, double p) {
    fp.patch_pressure_pa.push_back(p);
    return static_cast<int>(fp.patch_pressure_pa.size()) - 1;
  }
  template <class ValueAt>
  double along(int k, ValueAt value_at) const {  // fine face k along an edge of f-subdivided level faces
    const int kc = k / f_;
    const double u = (k % f_ + 0.5) / f_ - 0.5;  // (-0.5, 0.5) from the level face's midpoint
    const double v0 = value_at(kc);
    const double v1 = value_at(u >= 0 ? kc + 1 : kc - 1);
    return v0 + std::abs(u) * (v1 - v0);
  }
  static bool real_edge(int patch) { return patch == GapGrid::kDrain || patch == GapGrid::kTip; }

  // The r = const edges (xi lo and hi) of every fine row.
  void radial_edges(FilmProblem& fp) const {
    fp.edge_xi_lo.resize(F_.n_eta);
    fp.edge_xi_hi.resize(F_.n_eta);
    fp.edge_xi_hi_pressure_pa.assign(F_.n_eta, std::numeric_limits<double>::quiet_NaN());
    for (int jf = 0; jf < F_.n_eta; ++jf) {
      const int jc = row(z_.j0 + jf / f_);
      auto row_face = [this](int i, int s) {
        return [this, i, s](int kc) { return face_pressure(G_.index(i, row(z_.j0 + kc)), s); };
      };
      const int lo_edge = z_.i0 == 0 ? pr_.edge_xi_lo[jc] : -1;
      fp.edge_xi_lo[jf] = real_edge(lo_edge) ? lo_edge : virtual_patch(fp, along(jf, row_face(z_.i0, 0)));
      const int hi_edge = z_.i1 == nx_ - 1 ? pr_.edge_xi_hi[jc] : -1;
      if (real_edge(hi_edge)) {
        fp.edge_xi_hi[jf] = hi_edge;
        if (hi_edge == GapGrid::kTip && fp.cell_patch[F_.index(F_.n_xi() - 1, jf)] == kFilmCell)
          fp.edge_xi_hi_pressure_pa[jf] = tip_pressure(X_.pair, X_.space_pa, F_.eta_c(jf));
      } else {
        fp.edge_xi_hi[jf] = virtual_patch(fp, along(jf, row_face(z_.i1, 1)));
      }
    }
  }

  // The theta = const edges (eta lo and hi) of every fine column.
  void angular_edges(FilmProblem& fp) const {
    fp.edge_eta_lo.resize(F_.n_xi());
    fp.edge_eta_hi.resize(F_.n_xi());
    for (int if_ = 0; if_ < F_.n_xi(); ++if_) {
      auto col_face = [this](int j, int s) {
        return [this, j, s](int kc) { return face_pressure(G_.index(std::clamp(z_.i0 + kc, 0, nx_ - 1), j), s); };
      };
      fp.edge_eta_lo[if_] = virtual_patch(fp, along(if_, col_face(z_.j0, 2)));
      fp.edge_eta_hi[if_] = virtual_patch(fp, along(if_, col_face(row(z_.j0 + z_.nj - 1), 3)));
    }
  }

  // The level's pressure at the face of cell a across side s: linear
  // between the centres, the patch's value from the located boundary on; on
  // the level's own domain edge, its Dirichlet value.
  double face_pressure(int a, int s) const {
    const int b = G_.neighbour(a, s);
    if (b < 0) {
      const double pe = edge_pressure(pr_, a, s);
      return std::isnan(pe) ? sol_.p_pa[a] : pe;
    }
    const int la = pr_.cell_patch[a], lb = pr_.cell_patch[b];
    const double pa = sol_.p_pa[a], pb = sol_.p_pa[b];
    if (la == kFilmCell && lb >= 0) {
      const double fr = gg_.boundary_fraction[4 * static_cast<std::size_t>(a) + s];
      return std::isnan(fr) || fr < 0.5 ? pb : pa + 0.5 / fr * (pb - pa);
    }
    if (la >= 0 && lb == kFilmCell) {
      const double fr = gg_.boundary_fraction[4 * static_cast<std::size_t>(b) + (s ^ 1)];
      return std::isnan(fr) || fr < 0.5 ? pa : pb + 0.5 / fr * (pa - pb);
    }
    return 0.5 * (pa + pb);
  }

  // Every fine cell's h, dh/dt, surface speed and (thermal) temperature.
  void fields(FilmProblem& fp) const {
    const int n = F_.cells();
    fp.h_m.resize(n);
    fp.dhdt_m_per_s.resize(n);
    fp.u_xi_m_per_s.assign(n, 0.0);
    fp.u_eta_m_per_s.resize(n);
    const bool thermal = pr_.temperature_k_cell.size() == static_cast<std::size_t>(G_.cells());
    if (thermal) fp.temperature_k_cell.resize(n);
    for (int jf = 0; jf < F_.n_eta; ++jf) {
      const double t = F_.eta_c(jf);
      const double hs = shaping_depth(X_.d, X_.pair, gear_, t), rs = shape_rate(X_.d, X_.pair, gear_, X_.wg, t, F_.d_eta());
      const int jc = row(z_.j0 + jf / f_);
      for (int if_ = 0; if_ < F_.n_xi(); ++if_) {
        const int c = F_.index(if_, jf);
        const double r = F_.xi_c(if_);
        fp.h_m[c] = interpolated(false, r, t) + hs;
        fp.dhdt_m_per_s[c] = interpolated(true, r, t) + rs;
        fp.u_eta_m_per_s[c] = X_.wg * r;
        if (thermal) fp.temperature_k_cell[c] = parent_temperature(G_.index(z_.i0 + if_ / f_, jc));
      }
    }
  }

  // The level's h (rate: dh/dt) less the shaping at its cell c: the rigid
  // plane and the deformation, smooth; the shaping (steps) is added exact.
  double smooth(int c, bool rate) const {
    const int j = c / nx_;
    const double t = G_.eta_c(j);
    return rate ? (pr_.dhdt_m_per_s.empty() ? 0.0 : pr_.dhdt_m_per_s[c]) -
                      shape_rate(X_.d, X_.pair, gear_, X_.wg, t, G_.d_eta())
                : pr_.h_m[c] - shaping_depth(X_.d, X_.pair, gear_, t);
  }

  // smooth() interpolated bilinearly at the gear-frame point (r, t).
  double interpolated(bool rate, double r, double t) const {
    int i = 0;
    while (i < nx_ - 2 && G_.xi_c(i + 1) <= r) ++i;
    const int i1 = std::min(i + 1, nx_ - 1);
    const double wr = i1 > i ? (r - G_.xi_c(i)) / (G_.xi_c(i1) - G_.xi_c(i)) : 0.0;  // linear past the end cells
    const double y = (t - G_.eta_c(0)) / G_.d_eta();
    int ja = static_cast<int>(std::floor(y));
    double wt = y - ja;
    int jb = ja + 1;
    if (periodic_) {
      ja = row(ja);
      jb = row(jb);
    } else if (ny_ == 1) {
      ja = jb = 0;
      wt = 0;
    } else {  // linear past the end rows
      ja = std::clamp(ja, 0, ny_ - 2);
      jb = ja + 1;
      wt = y - ja;
    }
    auto at = [&](int ii, int jj) { return smooth(G_.index(ii, jj), rate); };
    return (1 - wt) * ((1 - wr) * at(i, ja) + wr * at(i1, ja)) + wt * ((1 - wr) * at(i, jb) + wr * at(i1, jb));
  }

  // The temperature of the level's cell pc under a fine cell; a patch cell's:
  // its film neighbours' mean.
  double parent_temperature(int pc) const {
    double T = pr_.temperature_k_cell[pc];
    if (pr_.cell_patch[pc] != kFilmCell) {
      double sum = 0;
      int cnt = 0;
      for (int s = 0; s < 4; ++s) {
        const int nb = G_.neighbour(pc, s);
        if (nb >= 0 && pr_.cell_patch[nb] == kFilmCell) { sum += pr_.temperature_k_cell[nb]; ++cnt; }
      }
      T = cnt ? sum / cnt : pr_.temperature_k;
    }
    return T;
  }

  const Context& X_;
  const ZoomZone& z_;
  const GapGrid& gg_;
  const FilmProblem& pr_;
  const FilmSolution& sol_;
  const StructuredGrid& G_;
  const GapGrid& fg_;
  const StructuredGrid& F_;
  const int nx_, ny_, f_, gear_;
  const bool periodic_;
};

}  // namespace

GapGrid zone_gap_grid(const Context& X, const Level& L, const ZoomZone& z) {
  const StructuredGrid& G = L.gg.grid;
  const int f = X.zo.factor;
  const int mi = z.i1 - z.i0 + 1;
  const double t0 = G.eta0 + z.j0 * G.d_eta();
  const StructuredGrid sub = StructuredGrid::polar(G.xi_faces[z.i0], G.xi_faces[z.i1 + 1], mi * f, t0,
                                                   t0 + z.nj * G.d_eta(), z.nj * f, false);
  return build_gap_subgrid(X.d, X.pair, L.gg.gear, L.gg.phi_rad, sub);
}

int cavitated_edge_cells(const Level& L, const ZoomZone& z) {
  const StructuredGrid& G = L.gg.grid;
  int n = 0;
  if (!L.sol.theta.empty())
    for (int jj = 0; jj < z.nj; ++jj)
      for (int i = z.i0; i <= z.i1; ++i) {
        if (jj != 0 && jj != z.nj - 1 && i != z.i0 && i != z.i1) continue;
        const int c = G.index(i, level_row(G, z.j0 + jj));
        if (L.pr.cell_patch[c] == kFilmCell && L.sol.theta[c] < 1 - 1e-12) ++n;
      }
  return n;
}

FilmProblem zone_problem(const Context& X, const Level& L, const ZoomZone& z, const GapGrid& fine_gap) {
  return ZoneProblem(X, L, z, fine_gap).build();
}

}  // namespace egm::zoom
