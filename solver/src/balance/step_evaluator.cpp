#include "balance/step_evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/fixed_gap.hpp"

namespace egm::march {

template <int N>
StepEvaluator<N>::StepEvaluator(const Design& d, const OperatingCondition& op, const ModelOptions& o,
                                const GearPair& pair, StepGeometries& geometry, WarmStarts& warm,
                                DeformationState<N>& deformation, const ThermalState<N>& thermal,
                                const ThermalShape<N>& shape, const BushingBalance<N>& balance)
    : d_(d), op_(op), o_(o), pair_(pair), geometry_(geometry), warm_(warm), deformation_(deformation),
      thermal_(thermal), shape_(shape), balance_(balance) {
  const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  sigma_ = o.film.flow_factors ? sig : 0.0;
  if (o.contact && sig > 0) {
    law_ = design_contact_law(d);
    contact_ = TabulatedContact(*law_, sig);
  }
  // a film cell counts as in contact where asperities carry more than 1e-4
  // of the delivery pressure difference
  contact_threshold_ = 1e-4 * std::max(op.outlet_pressure_pa - op.case_pressure_pa, 1e5);
}

template <int N>
StepEval<N> StepEvaluator<N>::eval(int step, const Vec& h, const Vec& r, bool relax_deformation, bool responses) {
  const StepGeometry& sg = geometry_.at(step);
  StepEval<N> E;
  for (int gap = 0; gap < kGaps<N>; ++gap)
    if (!solve_gap(step, gap, h, r, responses, E)) return E;
  if (o_.deformation && o_.elastic) update_deformation(step, relax_deformation, E);
  assemble(sg, r, E);
  E.ok = true;
  return E;
}

template <int N>
void StepEvaluator<N>::gap_a_problem(int step, int g, const Vec& h, const Vec& r, FilmProblem& pr) const {
  const StepGeometry& sg = geometry_.built(step);
  const GapGrid& gg = *sg.gg[g];
  const int n = gg.grid.cells();
  pr.grid = &gg.grid;
  pr.cell_patch = gg.cell_patch;
  pr.boundary_fraction = gg.boundary_fraction;
  pr.edge_xi_lo.assign(gg.grid.n_eta, GapGrid::kDrain);
  pr.edge_xi_hi.assign(gg.grid.n_eta, GapGrid::kTip);
  pr.patch_pressure_pa = sg.bp[g].patch_pa;
  pr.edge_xi_hi_pressure_pa = sg.bp[g].tip_face_pa;
  pr.h_m.resize(n);
  pr.dhdt_m_per_s.resize(n);
  pr.u_xi_m_per_s.assign(n, 0.0);
  pr.u_eta_m_per_s.resize(n);
  const double wg = pair_.angular_velocity(g, op_.speed_rad_per_s);
  const std::vector<double>& u = deformation_.at(step)[g];
  const std::vector<double>& uT = shape_.at(step, g);
  const bool def = o_.deformation && u.size() == static_cast<std::size_t>(n);
  const bool tdef = uT.size() == static_cast<std::size_t>(n);
  const auto& M = sg.modes[g];
  for (int c = 0; c < n; ++c) {
    pr.h_m[c] = M[0][c] * h[0] + M[1][c] * h[1] + M[2][c] * h[2] + sg.shape_h[g][c] + (def ? u[c] : 0.0) +
                (tdef ? uT[c] : 0.0);
    pr.dhdt_m_per_s[c] = M[0][c] * r[0] + M[1][c] * r[1] + M[2][c] * r[2] + sg.shape_dhdt[g][c];
    pr.u_eta_m_per_s[c] = wg * gg.grid.xi_c(c % gg.grid.n_xi());
  }
  pr.fluid = d_.fluid;
  pr.temperature_k = op_.temperature_k;
  const std::vector<double>& T = thermal_.at(step, g);
  if (o_.thermal && T.size() == static_cast<std::size_t>(n)) pr.temperature_k_cell = T;
  pr.sigma1_m = d_.gears.roughness_rq_m;
  pr.sigma2_m = d_.bushing.roughness_rq_m;
}

// Gap B's films: the gears' B faces against the solid bearing at the uniform
// rigid gap hb (rate rb) plus the gears' face shaping (alike on both faces);
// boundary, groove and tooth-space pressures as gap A's; with the elastic
// deformation the solid bearing's and the gears' B faces' (faces 2, 3), with
// the thermal model its own film temperatures and thermal deformation.
template <int N>
void StepEvaluator<N>::gap_b_problem(int step, int g, double hb, double rb, const FilmProblem& pa,
                                     FilmProblem& pr) const {
  const StepGeometry& sg = geometry_.built(step);
  const int n = sg.gg[g]->grid.cells();
  pr.grid = pa.grid;
  pr.cell_patch = pa.cell_patch;
  pr.boundary_fraction = pa.boundary_fraction;
  pr.edge_xi_lo = pa.edge_xi_lo;
  pr.edge_xi_hi = pa.edge_xi_hi;
  pr.patch_pressure_pa = pa.patch_pressure_pa;
  pr.edge_xi_hi_pressure_pa = pa.edge_xi_hi_pressure_pa;
  pr.u_xi_m_per_s = pa.u_xi_m_per_s;
  pr.u_eta_m_per_s = pa.u_eta_m_per_s;
  pr.h_m.resize(n);
  pr.dhdt_m_per_s.resize(n);
  const std::vector<double>& ub = deformation_.at(step)[2 + g];  // gap B's elastic deformation (EHD), if any
  const std::vector<double>& ubT = shape_.at(step, 2 + g);       // and thermal
  const bool def = o_.deformation && ub.size() == static_cast<std::size_t>(n);
  const bool tdef = ubT.size() == static_cast<std::size_t>(n);
  for (int c = 0; c < n; ++c) {
    pr.h_m[c] = hb + sg.shape_h[g][c] + (def ? ub[c] : 0.0) + (tdef ? ubT[c] : 0.0);
    pr.dhdt_m_per_s[c] = rb + sg.shape_dhdt[g][c];
  }
  pr.fluid = d_.fluid;
  pr.temperature_k = op_.temperature_k;
  const std::vector<double>& T = thermal_.at(step, 2 + g);
  if (o_.thermal && T.size() == static_cast<std::size_t>(n)) pr.temperature_k_cell = T;
  pr.sigma1_m = d_.gears.roughness_rq_m;
  pr.sigma2_m = d_.bushing.roughness_rq_m;
}

template <int N>
bool StepEvaluator<N>::solve_gap(int step, int gap, const Vec& h, const Vec& r, bool responses, StepEval<N>& E) {
  const StepGeometry& sg = geometry_.built(step);
  GapEval& G = E.gap[gap];
  // gap B's films always carry their responses (its stiffness and damping)
  const bool with_responses = gap == 1 || responses;
  double hsum = 0, asum = 0;
  for (int g = 0; g < 2; ++g) {
    FilmProblem& pr = G.problem[g];
    if (gap == 0) gap_a_problem(step, g, h, r, pr);
    else gap_b_problem(step, g, h[N - 1], r[N - 1], E.gap[0].problem[g], pr);
    warm_.start(step, 2 * gap + g, geometry_, gap == 0, pr);
    const auto& modes = gap == 0 ? sg.modes[g] : sg.mode_b[g];
    G.film[g] = with_responses ? solve_film(pr, o_.film, &modes, &modes) : solve_film(pr, o_.film);
    ++film_solves_;
    const FilmSolution& S = G.film[g];
    if (S.summary.ok() && o_.film.cavitation == CavitationModel::MassConserving) warm_.keep(step, 2 * gap + g, S);
    if (!S.summary.ok()) {
      E.message = std::string(gap == 1 ? "gap B (solid bearing), " : "") + (g == 0 ? "drive" : "driven") + " gear: " +
                  S.summary.BriefReport();
      return false;
    }
    integrate_loads(*sg.gg[g], pr, S, modes, with_responses, G, g, &hsum, &asum);
  }
  G.h_avg = hsum / asum;
  G.contact_area /= asum;
  return true;
}

template <int N>
void StepEvaluator<N>::integrate_loads(const GapGrid& gg, const FilmProblem& pr, const FilmSolution& S,
                                       const std::vector<std::vector<double>>& modes, bool responses, GapEval& G,
                                       int g, double* hsum, double* asum) const {
  const int n = gg.grid.cells();
  const int nmodes = static_cast<int>(modes.size());
  G.contact_p[g].assign(n, 0.0);
  for (int c = 0; c < n; ++c) {
    const double AL = gg.film_load_area_m2[c];
    if (pr.cell_patch[c] != kFilmCell) {
      if (AL > 0) {
        const Vec2 pl = gg.film_load_centre_bushing_m[c];
        G.film_load += (S.p_pa[c] - op_.case_pressure_pa) * AL * Vec3(1.0, pl.y, pl.x);
      }
      continue;
    }
    const Vec2 pl = gg.film_load_centre_bushing_m[c];
    const Vec3 w(1.0, pl.y, pl.x);
    const double A = pr.film_area(c);
    G.film_load += (S.p_pa[c] - op_.case_pressure_pa) * AL * w;
    for (int k = 0; k < nmodes && responses; ++k) {
      G.damping.col(k) += S.squeeze_response_pa[k][c] * AL * w;
      G.film_stiffness.col(k) += S.gap_response_pa[k][c] * AL * w;
    }
    if (contact_.active()) {
      double pc, dpc, ar;
      contact_.at(pr.h_m[c], &pc, &dpc, &ar);
      G.contact_p[g][c] = pc;
      G.contact_load += pc * AL * w;
      for (int k = 0; k < nmodes; ++k) G.contact_stiffness.col(k) += dpc * modes[k][c] * AL * w;
      if (pc > contact_threshold_) G.contact_area += A;
      G.contact_friction_power += d_.contact.friction_coefficient * pc * std::abs(pr.u_eta_m_per_s[c]) * A;
    }
    G.h_min = std::min(G.h_min, pr.h_m[c]);
    *hsum += pr.h_m[c] * A;
    *asum += A;
  }
}

// The faces carry the film pressure and, where the asperities touch, the
// contact pressure (nominal, as in the balance): both deform them. Each
// gap's two faces (N = 4: gap B's, the solid bearing's and the gears' B faces).
template <int N>
void StepEvaluator<N>::update_deformation(int step, bool relax, StepEval<N>& E) {
  const StepGeometry& sg = geometry_.built(step);
  FaceFields<N> un;
  auto face_load = [](const FilmSolution& S, const std::vector<double>& pc) {
    std::vector<double> load = S.p_pa;
    if (!pc.empty())
      for (std::size_t c = 0; c < load.size(); ++c) load[c] += pc[c];
    return load;
  };
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    const GapEval& G = E.gap[gap];
    const std::array<std::vector<double>, 2> load{face_load(G.film[0], G.contact_p[0]),
                                                  face_load(G.film[1], G.contact_p[1])};
    const std::array<const GapGrid*, 2> grids{sg.gg[0].get(), sg.gg[1].get()};
    std::array<std::vector<double>, 2> uf;
    if (gap == 0)
      o_.deformation->displacement(d_, pair_, grids, {&load[0], &load[1]}, op_, uf);
    else
      o_.deformation->displacement_gap_b(d_, pair_, grids, {&load[0], &load[1]}, op_, uf);
    un[2 * gap] = std::move(uf[0]);
    un[2 * gap + 1] = std::move(uf[1]);
  }
  E.deformation_change = deformation_.relax_towards(step, un, o_.ehd_relaxation, relax);
  E.u_new = std::move(un);
}

// Asymmetric (N = 4): the gears' axial equilibrium (row 3) is gap A's film
// + contact force on their A faces against gap B's on their B faces. The
// tooth spaces push on no axial face of the gears (they are voids through the
// width) and the grooves, the same on both sides (the solid bearing mirrors
// the bushing's face), push both faces equally over the same areas: they
// cancel and do not appear. R_3 = F_A - F_B > 0 pushes the gears towards the
// solid bearing (h_B closes, gap A opens).
template <int N>
void StepEvaluator<N>::assemble(const StepGeometry& sg, const Vec& r, StepEval<N>& E) const {
  const GapEval& A = E.gap[0];
  const Vec3& balance = balance_.load();
  if constexpr (N == 3) {
    E.damping = A.damping;
    E.film_stiffness = A.film_stiffness;
    E.contact_stiffness = A.contact_stiffness;
    E.residual = A.film_load + A.contact_load + sg.ext - balance;
  } else {
    const GapEval& B = E.gap[1];
    E.damping.template topLeftCorner<3, 3>() = A.damping;
    E.film_stiffness.template topLeftCorner<3, 3>() = A.film_stiffness;
    E.contact_stiffness.template topLeftCorner<3, 3>() = A.contact_stiffness;
    E.damping.row(3).template head<3>() = A.damping.row(0);
    E.film_stiffness.row(3).template head<3>() = A.film_stiffness.row(0);
    E.contact_stiffness.row(3).template head<3>() = A.contact_stiffness.row(0);
    E.damping(3, 3) = -B.damping(0, 0);
    E.film_stiffness(3, 3) = -B.film_stiffness(0, 0);
    E.contact_stiffness(3, 3) = -B.contact_stiffness(0, 0);
    E.residual.template head<3>() = A.film_load + A.contact_load + sg.ext - balance;
    E.residual[3] = A.film_load[0] + A.contact_load[0] - (B.film_load[0] + B.contact_load[0]);
  }
  if (!balance_.has_friction()) return;
  // Casing friction on the block's axial motion: an axial force against the
  // velocity v of the block's face centroid c, applied there (force and its
  // moments about x and y: it resists the translation, not a tilt about c).
  // The seed's floating bearing only translates (1 DOF), where this v is its
  // dh0/dt; with our 3 DOFs, taking v = dh0/dt at T0 with a pure force lets
  // the block pivot freely about T0 while friction holds h0 back. Its slope
  // -F'(v) w N^T joins the damping d(load)/d(rate): the implicit step's
  // Jacobian, the pseudo-transient settling and the monodromy.
  //
  // Asymmetric (N = 4): z normal to the faces, from the solid bearing towards
  // the floating block; the solid bearing's face at z = 0, the gears' faces
  // at z_g (B side) and z_g + W (A side, W the face width), the block's face
  // plane z_b(x, y). Then h_B = z_g and h_A(x, y) = z_b(x, y) - z_g - W, so
  // the block's absolute axial velocity at c, what the casing friction sees,
  // is v = dz_b/dt = dh_A(c)/dt + dz_g/dt = N(c) . (dh0, dh1, dh2)/dt + dh_B/dt
  // (gears moving towards the block with the block still: gap A closes as
  // fast as gap B opens, v = 0). The friction acts on the block only (rows
  // 0-2); dF/dr_B = F'(v) enters column 3 of those rows.
  const double v = balance_.block_velocity(r);
  E.friction_force = balance_.friction().force_n(v);
  const double dF = balance_.friction().derivative_n_s_per_m(v);
  const Vec3& w = balance_.friction_lever();
  const Vec3& Nw = balance_.friction_weights();
  if constexpr (N == 3) {
    E.residual -= E.friction_force * w;
    E.damping -= dF * w * Nw.transpose();
  } else {
    E.residual.template head<3>() -= E.friction_force * w;
    E.damping.template topLeftCorner<3, 3>() -= dF * w * Nw.transpose();
    E.damping.col(3).template head<3>() -= dF * w;
  }
}

template <int N>
FilmThicknessRange StepEvaluator<N>::film_range(const StepEval<N>& E, int step, int gap) const {
  FilmThicknessRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int g = 0; g < 2; ++g) {
    const FilmThicknessRange f = film_thickness_range(E.gap[gap].problem[g], geometry_.built(step).shape_h[g]);
    r.min_m = std::min(r.min_m, f.min_m);
    r.max_m = std::max(r.max_m, f.max_m);
  }
  return r;
}

template class StepEvaluator<3>;
template class StepEvaluator<4>;

}  // namespace egm::march
