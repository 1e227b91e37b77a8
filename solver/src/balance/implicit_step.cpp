#include "balance/implicit_step.hpp"

#include <algorithm>
#include <cstdio>

namespace egm::march {

namespace {
// Relative size (of the smallest gap) below which a Newton correction is
// accepted without re-evaluating the film: the linearised step is then exact
// to far below the step tolerance.
constexpr double kAcceptCorrection = 1e-3;
// half-way retreats of the EHD update after a failed evaluation, per implicit step
constexpr int kEhdRetreats = 4;
// halvings of a Newton correction whose evaluation failed
constexpr int kStepBacktracks = 6;

// The Newton correction of h: J dh = -R with J = dR/dh + (1/dt) dR/dr,
// limited so that the smallest film thickness does not collapse in one step.
template <int N>
VecN<N> newton_correction(const StepEval<N>& E, double dt, double sigma) {
  const MatN<N> J = E.film_stiffness + E.contact_stiffness + E.damping / dt;
  VecN<N> dh = J.fullPivLu().solve(-E.residual);
  const double hmin = std::max(E.gap_min(), 1e-9);
  double worst;
  if constexpr (N == 3) worst = std::max({-dh[0], -dh[1], -dh[2], 0.0});
  else worst = std::max({-dh[0], -dh[1], -dh[2], -dh[3], 0.0});
  if (worst > 0.5 * hmin + 2 * sigma) dh *= (0.5 * hmin + 2 * sigma) / worst;
  return dh;
}

template <int N>
std::string step_failure(const StepEval<N>& E, const BushingBalance<N>& balance, const ModelOptions& o, bool ehd,
                         int updates, double phi_rad) {
  char b[240];
  if (ehd && updates >= o.max_ehd_iterations)
    std::snprintf(b, sizeof b, "step at %.2f deg: the deformation did not settle in %d EHD updates (change %.2e m, "
                  "tolerance %.1e m)", phi_rad * 180 / kPi, updates, E.deformation_change, o.ehd_tolerance_m);
  else
    std::snprintf(b, sizeof b, "step at %.2f deg did not reach equilibrium in %d iterations (residual %.2e)",
                  phi_rad * 180 / kPi, o.max_step_iterations, balance.norm(E.residual));
  return b;
}
}  // namespace

// Newton on h at the current deformation u; once h is in equilibrium there,
// u moves (DeformationState::accelerate) and Newton resumes. Done when both
// the balance and u hold. A failed evaluation after a correction means the
// correction went too far (a film solve that cannot converge where a corner
// of the gap has nearly closed, a film pressure beyond 1 GPa): half of it is
// taken back; after an EHD update, the update is.
// (One loop over Newton iterations and EHD updates that share their counters:
// kept whole so that its control flow can be read at once.)
template <int N>
bool implicit_step(StepEvaluator<N>& steps, DeformationState<N>& deformation, const BushingBalance<N>& balance,
                   const ModelOptions& o, int step, double dt, const VecN<N>& h_prev, VecN<N>& h, StepEval<N>& E,
                   int* iters, std::string* msg) {
  using Vec = VecN<N>;
  deformation.reset_acceleration(step);
  const bool ehd = o.deformation && o.elastic;
  // a failed step leaves the deformation it started from (its retries as
  // substeps start there, not from an iterate that failed)
  const FaceFields<N> u_entry = ehd ? deformation.at(step) : FaceFields<N>{};
  auto fail = [&]() {
    if (ehd) deformation.at(step) = u_entry;
    return false;
  };
  int newton = 0, updates = 0, retreats = 0, backtracks = 0;
  Vec last_dh = Vec::Zero();  // the last Newton correction (zero after an EHD update)
  auto update_deformation = [&]() {
    deformation.accelerate(step, E.u_new);
    ++updates;
    newton = 0;
    last_dh.setZero();
  };
  for (int it = 0;; ++it) {
    const Vec r = (h - h_prev) / dt;
    E = steps.eval(step, h, r, false);
    *iters = it + 1;
    if (!E.ok) {
      if (last_dh.template lpNorm<Eigen::Infinity>() > 0 && backtracks < kStepBacktracks) {
        last_dh *= 0.5;
        h -= last_dh;
        ++backtracks;
        continue;
      }
      if (updates > 0 && retreats < kEhdRetreats && deformation.retreat(step)) { ++retreats; newton = 0; continue; }
      *msg = E.message;
      return fail();
    }
    const bool balanced = balance.norm(E.residual) <= o.step_tolerance;
    const bool settled = !ehd || E.deformation_change <= o.ehd_tolerance_m;
    if (balanced && settled) return true;
    if (balanced || newton >= o.max_step_iterations) {
      if (!balanced || updates >= o.max_ehd_iterations) break;
      update_deformation();
      continue;
    }
    ++newton;
    const Vec dh = newton_correction(E, dt, steps.sigma());
    h += dh;
    last_dh = dh;
    const double hmin = std::max(E.gap_min(), 1e-9);
    if (dh.template lpNorm<Eigen::Infinity>() < kAcceptCorrection * std::max(hmin, steps.sigma())) {
      if (settled) return true;
      if (updates >= o.max_ehd_iterations) break;
      update_deformation();
    }
  }
  *msg = step_failure(E, balance, o, ehd, updates, steps.phi(step));
  return fail();
}

template bool implicit_step<3>(StepEvaluator<3>&, DeformationState<3>&, const BushingBalance<3>&, const ModelOptions&, int,
                               double, const VecN<3>&, VecN<3>&, StepEval<3>&, int*, std::string*);
template bool implicit_step<4>(StepEvaluator<4>&, DeformationState<4>&, const BushingBalance<4>&, const ModelOptions&, int,
                               double, const VecN<4>&, VecN<4>&, StepEval<4>&, int*, std::string*);

}  // namespace egm::march
