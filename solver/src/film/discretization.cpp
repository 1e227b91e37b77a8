// The finite-volume discretisation of the film (docs/model.md §4): see discretization.hpp.
#include "film/discretization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/flow_factors.hpp"
#include "film/per_thread_cache.hpp"

namespace egm::film {

namespace {

// Film cells are the unknowns, numbered in cell order.
void number_unknowns(const FilmProblem& pr, Discretization& D) {
  const int n = pr.grid->cells();
  D.unknown.assign(n, -1);
  D.cell_of.reserve(n);
  D.inner.reserve(2 * static_cast<std::size_t>(n));  // (at most two faces per cell from the lower-index side)
  for (int c = 0; c < n; ++c)
    if (pr.cell_patch[c] == kFilmCell) {
      D.unknown[c] = static_cast<int>(D.cell_of.size());
      D.cell_of.push_back(c);
    }
}

// The flow coefficients of a cell as functions of its gap (docs/model.md §4).
struct CoefficientLaw {
  double sigma, ratio;
  // Below H = 0.5 the Patir-Cheng fits are not valid (docs/model.md §4). Our
  // continuation: the pressure-flow coefficient phi_x h^3/12 is held at its
  // H = 0.5 value (the factor alone held would let h^3 close the film while
  // the Couette transport h_T stays finite, and the film would need unbounded
  // pressures to pass it); contact carries the load there.
  double h_flow_min;
  explicit CoefficientLaw(const SolverRoughness& r) : sigma(r.sigma_m), ratio(r.ratio), h_flow_min(0.5 * r.sigma_m) {}
  // The coefficients at h and, with slopes, their derivatives (analytic:
  // d h_T / dh = phi_c; 0 where held, below H = 0.5 or at the h floor).
  CellCoef at(double h, bool slopes) const {
    CellCoef k{};
    const double hf = std::max(h, h_flow_min);
    const flow::FilmFactors ff = flow::film_factors(h, sigma, slopes);
    const double px = ff.phi_x;
    k.k = px * hf * hf * hf / 12.0;
    k.ht = ff.hT + (sigma > 0 ? sigma * ratio * ff.Phi_s : 0.0);
    k.phic = ff.phi_c;
    if (slopes) {
      const double dpx = sigma > 0 ? ff.phi_x_slope / sigma : 0.0;
      k.dk = dpx * hf * hf * hf / 12.0 + (h > h_flow_min ? px * hf * hf / 4.0 : 0.0);
      k.dht = k.phic + (sigma > 0 ? ratio * ff.Phi_s_slope : 0.0);
      k.dphic = ff.phi_c_slope;
    }
    return k;
  }
};

// The temperature factors of the film cells (see FilmProblem::temperature_k_cell;
// null without a temperature field). They depend on the fluid, the temperature
// field and the film cells alone, which the march holds for a period of many
// solves: kept per thread by a hash of the three.
std::shared_ptr<const TemperatureFactors> temperature_factors(const FilmProblem& pr, const Discretization& D) {
  if (pr.temperature_k_cell.empty()) return nullptr;
  const Fluid& f = pr.fluid;
  const double T_ref = pr.temperature_k;
  const double s_ref = f.density_kg_per_m3(kAtmosphere_Pa, T_ref) / f.viscosity_pa_s(kAtmosphere_Pa, T_ref);
  Fnv1a key;
  key.mix(static_cast<std::uint64_t>(f.kind));
  for (double v : {T_ref, f.constant_density_kg_per_m3, f.constant_viscosity_pa_s, f.constant_bulk_modulus_pa,
                   f.constant_reference_pressure_pa})
    key.mix(v);
  for (double v : pr.temperature_k_cell) key.mix(v);
  for (int c : D.cell_of) key.mix(static_cast<std::uint64_t>(c));
  const std::shared_ptr<TemperatureFactors> tfs = per_thread_cached<TemperatureFactors>(key.value);
  const std::size_t nu = D.cell_of.size();
  if (tfs->conductance.size() != nu) {
    // (filled aside and moved in at the end: a law that throws part way,
    // e.g. water below its Vogel temperature, leaves the entry empty)
    std::vector<double> conductance(nu, 1.0), viscosity_part(nu);
    for (std::size_t u = 0; u < nu; ++u) {
      const double Tc = pr.temperature_k_cell[D.cell_of[u]];
      const double part = f.viscosity_temperature_part(Tc), rho = f.density_kg_per_m3(kAtmosphere_Pa, Tc);
      viscosity_part[u] = part;
      // (= density / viscosity_pa_s at one atmosphere, bit for bit)
      if (Tc != T_ref) conductance[u] = rho / f.viscosity_from_parts(kAtmosphere_Pa, rho, part) / s_ref;
    }
    tfs->viscosity_part = std::move(viscosity_part);
    tfs->conductance = std::move(conductance);
  }
  return tfs;
}

// Per film cell its coefficients at the floored gap (with the derivatives for
// the gap sensitivities where the gap is above the floor), the Poiseuille
// coefficient times the temperature factor; its film area and squeeze rate.
void cell_coefficients(const FilmProblem& pr, const FilmOptions& o, Discretization& D) {
  const SolverRoughness rough = solver_roughness(pr, o);
  const CoefficientLaw law(rough);
  const double floor = rough.h_floor_m;
  D.coef.resize(pr.grid->cells());
  const std::vector<double>* tf = D.temperature ? &D.temperature->conductance : nullptr;
  for (std::size_t u = 0; u < D.cell_of.size(); ++u) {
    const int c = D.cell_of[u];
    const double h = std::max(pr.h_m[c], floor);
    CellCoef& k = D.coef[c];
    k = law.at(h, pr.h_m[c] > floor);  // (the derivatives for the gap sensitivities)
    if (tf) {
      k.k *= (*tf)[u];
      k.dk *= (*tf)[u];
    }
  }
  D.squeeze.assign(D.cell_of.size(), 0.0);
  D.area.resize(D.cell_of.size());
  for (std::size_t u = 0; u < D.cell_of.size(); ++u) {
    const int c = D.cell_of[u];
    const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
    D.area[u] = pr.film_area(c);
    D.squeeze[u] = D.coef[c].phic * dh * D.area[u];
  }
}

// The faces of the film cells: an interior face once (from the lower-index
// cell), a face to a Dirichlet patch or the domain's Dirichlet edge as a
// boundary face, none at walls.
class FaceBuilder {
 public:
  FaceBuilder(const FilmProblem& pr, Discretization& D) : pr_(pr), D_(D) {}

  void add_faces_of(int c) {
    const StructuredGrid& G = *pr_.grid;
    const int nx = G.n_xi();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const int i = c % nx, j = c / nx;
    const double dxi = G.d_xi(i);
    // xi- and xi+ faces
    if (i > 0) add(c, 0, c - 1, 0, G.xi_face_length(i), 0.5 * dxi, 0.5 * G.d_xi(i - 1), -u_xi(c), -u_xi(c - 1), nan);
    else add(c, 0, -1, pr_.edge_xi_lo[j], G.xi_face_length(0), 0.5 * dxi, 0, -u_xi(c), 0, nan);
    if (i < nx - 1) add(c, 1, c + 1, 0, G.xi_face_length(i + 1), 0.5 * dxi, 0.5 * G.d_xi(i + 1), u_xi(c), u_xi(c + 1), nan);
    else add(c, 1, -1, pr_.edge_xi_hi[j], G.xi_face_length(nx), 0.5 * dxi, 0, u_xi(c), 0,
             pr_.edge_xi_hi_pressure_pa.empty() ? nan : pr_.edge_xi_hi_pressure_pa[j]);
    // eta- and eta+ faces
    const double L = G.eta_face_length(i), h = 0.5 * G.eta_spacing(i);
    if (const int N = G.neighbour(c, 2); N >= 0) add(c, 2, N, 0, L, h, h, -u_eta(c), -u_eta(N), nan);
    else add(c, 2, -1, pr_.edge_eta_lo[i], L, h, 0, -u_eta(c), 0, nan);
    if (const int N = G.neighbour(c, 3); N >= 0) add(c, 3, N, 0, L, h, h, u_eta(c), u_eta(N), nan);
    else add(c, 3, -1, pr_.edge_eta_hi[i], L, h, 0, u_eta(c), 0, nan);
  }

 private:
  double u_xi(int c) const { return pr_.u_xi_m_per_s.empty() ? 0.0 : pr_.u_xi_m_per_s[c]; }
  double u_eta(int c) const { return pr_.u_eta_m_per_s.empty() ? 0.0 : pr_.u_eta_m_per_s[c]; }

  // Face between film cell P and a neighbour across a face of length L, with
  // centre-to-face distances dP, dN, normal velocity (out of P) un.
  void add(int P, int side, int N_cell, int edge_label, double L, double dP, double dN, double un_P, double un_N,
           double p_override) {
    const FilmProblem& pr = pr_;
    Discretization& D = D_;
    if (N_cell >= 0 && pr.cell_patch[N_cell] == kFilmCell) {
      if (D.unknown[N_cell] < 0) return;
      const CellCoef &a = D.coef[P], &b = D.coef[N_cell];
      const double a_face = L / (dP / a.k + dN / b.k);
      const double w = dP / (dP + dN);
      const double ht = (dP * a.ht / a.k + dN * b.ht / b.k) / (dP / a.k + dN / b.k);  // flux-consistent with a_face (exact at a step)
      const double un = (1 - w) * un_P + w * un_N;
      // each interior face once: from the lower-index cell
      if (P < N_cell) D.inner.push_back({P, N_cell, a_face, 0.5 * un * ht * L, L, dP, dN, un, side, side ^ 1});
      return;
    }
    const int label = N_cell >= 0 ? pr.cell_patch[N_cell] : edge_label;
    if (label == kWallCell) return;
    const double pf = std::isnan(p_override) ? pr.patch_pressure_pa[label] : p_override;
    if (N_cell >= 0 && !pr.boundary_fraction.empty()) {  // cut cell: boundary where it really is
      const double f = pr.boundary_fraction[4 * static_cast<std::size_t>(P) + side];
      if (!std::isnan(f)) dP = f * (dP + dN);
    }
    D.bnd.push_back({P, label, pf, L * D.coef[P].k / dP, 0.5 * un_P * D.coef[P].ht * L, L, dP, un_P, side});
  }

  const FilmProblem& pr_;
  Discretization& D_;
};

}  // namespace

SolverRoughness solver_roughness(const FilmProblem& pr, const FilmOptions& o) {
  SolverRoughness r;
  r.sigma_m = o.flow_factors ? std::hypot(pr.sigma1_m, pr.sigma2_m) : 0.0;
  r.ratio = o.flow_factors ? flow::roughness_ratio(pr.sigma1_m, pr.sigma2_m) : 0.0;
  r.h_floor_m = std::max(o.h_floor_m, o.h_floor_sigma_fraction * r.sigma_m);
  return r;
}

Discretization discretize(const FilmProblem& pr, const FilmOptions& o, std::string* err) {
  Discretization D;
  number_unknowns(pr, D);
  D.temperature = temperature_factors(pr, D);
  cell_coefficients(pr, o, D);
  FaceBuilder faces(pr, D);
  for (int c : D.cell_of) faces.add_faces_of(c);
  if (pr.grid->n_eta == 1 && pr.grid->periodic_eta) { *err = "a periodic direction needs at least 2 cells"; }
  return D;
}

std::uint64_t pattern_key(const Discretization& D) {
  Fnv1a key;
  key.mix(static_cast<std::uint64_t>(D.cell_of.size()));
  for (const InteriorFace& f : D.inner)
    key.mix((static_cast<std::uint64_t>(D.unknown[f.P]) << 32) | static_cast<std::uint64_t>(D.unknown[f.N]));
  return key.value;
}

}  // namespace egm::film
