#include "march/settling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace egm::march {

namespace {

// Gaps beyond this are not a lateral lubricating film any more: lift-off.
constexpr double kLiftOffGap_m = 100e-6;
// The settling's switch from one step to the period average (relative residual).
constexpr double kCoarseSettling = 5e-3;

// The settling steps' averaged equilibrium at h (rates zero).
template <int N>
struct Averaged {
  VecN<N> R = VecN<N>::Zero();                     // residual
  MatN<N> K = MatN<N>::Zero(), C = MatN<N>::Zero();  // stiffness, damping
  double h_min = 1e9;                              // the thinnest film
};

template <int N>
class Settling {
 public:
  Settling(March<N>& M, Result& res)
      : M_(M), o_(M.o), res_(res), nsteps_(M.nsteps), stride_(nsteps_ % 4 == 0 ? nsteps_ / 4 : 1),
        navg_(static_cast<double>(nsteps_ / stride_)), settled_(nsteps_) {}

  // Settle, solve the temperature at every settling step at the settled
  // state (quasi-static), settle again, until the temperatures change less
  // than the tolerance (or max_thermal_settling rounds); then hand every
  // other step its temperatures and deformation.
  bool run(VecN<N>& h) {
    VecN<N> h_start = h;
    const int rounds = o_.thermal ? o_.max_thermal_settling : 1;
    for (int round = 0; round < rounds; ++round) {
      if (!settle_round(round, h, h_start)) return false;
      if (!o_.thermal) break;
      const double dT = thermal_round(round, h, h_start);
      // the march's once-per-period updates finish the coupling
      if (dT <= 4 * o_.thermal_tolerance_k) break;
    }
    if (o_.thermal && stride_ > 1) temperatures_of_the_other_steps(h);
    if (o_.deformation && o_.elastic && stride_ > 1) deformation_of_the_other_steps(h);
    return true;
  }

 private:
  bool settle_round(int round, VecN<N>& h, VecN<N>& h_start);
  bool averaged_at(const VecN<N>& h, bool coarse, Averaged<N>* a);
  double thermal_round(int round, VecN<N>& h, VecN<N>& h_start);
  void temperatures_of_the_other_steps(const VecN<N>& h);
  void deformation_of_the_other_steps(const VecN<N>& h);
  bool lift_off(const VecN<N>& h, const VecN<N>& R);
  // the settling step nearest above step s
  int settling_step_above(int s) const { return std::min(nsteps_ - 1, (s / stride_ + 1) * stride_ - 1); }

  March<N>& M_;
  const ModelOptions& o_;
  Result& res_;
  const int nsteps_, stride_;
  const double navg_;
  std::vector<StepEval<N>> settled_;  // the settling steps' last evaluations (thermal)
};

// The evaluation of the settling steps at h, averaged: one step (the last of
// the settling set) while `coarse`, else a quarter of the period's.
template <int N>
bool Settling<N>::averaged_at(const VecN<N>& h, bool coarse, Averaged<N>* a) {
  const int first = coarse ? nsteps_ - 1 : stride_ - 1;
  const double nset = coarse ? 1.0 : navg_;
  for (int s = first; s < nsteps_; s += stride_) {
    StepEval<N> Es = M_.steps.eval(s, h, VecN<N>::Zero());
    if (!Es.ok) return false;
    if (o_.thermal) settled_[s] = Es;
    a->R += Es.residual / nset;
    a->K += (Es.film_stiffness + Es.contact_stiffness) / nset;
    a->C += Es.damping / nset;
    a->h_min = std::min(a->h_min, Es.gap_min());
  }
  return true;
}

template <int N>
bool Settling<N>::lift_off(const VecN<N>& h, const VecN<N>& R) {
  if (!(h.maxCoeff() > kLiftOffGap_m && R[0] > 0)) return false;
  char b[240];
  std::snprintf(b, sizeof b, "no equilibrium: the bushing lifts off (gap beyond %.0f um and the face load still "
                "exceeds the balance force by %.3g N); a larger HP balance area is needed", kLiftOffGap_m * 1e6, R[0]);
  res_.status = EvalStatus::Failed;
  res_.message = b;
  return true;
}

// Pseudo-transient continuation: backward-Euler steps of the averaged motion
// (C/dtau + K) dh = -R with dtau doubling while the residual does not grow,
// i.e. the physical settling of the bushing at first and Newton's method at
// the end. At the periodic steady state the mean squeeze load is small, so
// this lands close to it.
//
// The long approach from the uniform start (the clipped steps of the
// physical settling) is taken on one step of the period (the last of the
// settling set) instead of the average of four: a quarter of the film
// solves. Its equilibrium differs from the average's by the load's
// fluctuation over the period, so the settling goes on to the average once
// one step's residual is below kCoarseSettling (or at once after a
// temperature update, which starts near the equilibrium). Not with elastic
// deformation: the settling relaxes the deformation of the steps it
// evaluates, and the elastic bushing has more than one equilibrium (Case 1B
// 100 bar 1000 rpm: 17.2 W with T1 thin, 12.3 W with T2 thin): settled this
// way it landed on the other one.
// (One iteration loop whose state -- the pseudo step, the coarse phase, the
// last norm -- is shared by all its branches: kept whole.)
template <int N>
bool Settling<N>::settle_round(int round, VecN<N>& h, VecN<N>& h_start) {
  // after a temperature update the state is near its equilibrium: start
  // with a long pseudo step (Newton-like) instead of the physical settling
  double dtau = round == 0 ? M_.period_s : 64 * M_.period_s, last_norm = -1;
  bool coarse = round == 0 && stride_ > 1 && !(o_.deformation && o_.elastic);
  for (int it = 0; it < 60; ++it) {
    Averaged<N> a;
    if (!averaged_at(h, coarse, &a)) {  // back off towards the last good state with a smaller pseudo step
      h = 0.5 * (h + h_start);
      dtau *= 0.25;
      continue;
    }
    h_start = h;
    const double nrm = M_.balance.norm(a.R);
    if (coarse && nrm <= kCoarseSettling) {  // on to the period average from here
      coarse = false;
      last_norm = -1;
      // near its equilibrium now: Newton-like steps, as after a temperature update
      dtau = std::max(dtau, 64 * M_.period_s);
      --it;
      continue;
    }
    if (lift_off(h, a.R)) return false;
    // Balanced, and in state too: with the elastic faces the equilibrium has
    // a nearly force-free tilt mode (Case 1B, 100 bar: h0 down and h2 up by
    // 1 um change the load by < 1 N, ~1e-4 of the balance force), along
    // which a small residual still leaves the state far from its root.
    // Also ask Newton's correction to be below the periodic tolerance (of
    // the mean gap).
    if (nrm <= o_.step_tolerance) {
      const VecN<N> dn = a.K.fullPivLu().solve(-a.R);
      if (!dn.allFinite() || dn.template lpNorm<Eigen::Infinity>() <= o_.periodic_tolerance * h.template head<3>().mean())
        break;
      dtau = std::max(dtau, 64 * M_.period_s);  // near the root: Newton-like steps
    }
    // grow the pseudo step while the residual does not blow up
    if (last_norm > 0) dtau *= nrm < 1.5 * last_norm ? 2.0 : 0.25;
    last_norm = nrm;
    if constexpr (N == 4) {
      // Gap B is uniform (rigid, unshaped): until its asperities touch, its
      // load is what the boundary pressures impose (no wedge), the same at
      // any h_B, and its computed stiffness d F_B / d h_B is noise that may
      // take either sign. With the wrong sign (K33 against the squeeze term
      // C33) the long pseudo steps would march h_B away from the equilibrium
      // (Case 2, 62 bar: from 5 to 13.5 um, where gap B's contact takes the
      // load at 1.2 um); drop it there, so that h_B moves as the settling
      // motion (squeeze-limited, clipped) until contact gives it a stiffness.
      // (The settling only: the march's steps are dominated by C / dt.)
      if (a.K(3, 3) * a.C(3, 3) < 0) a.K(3, 3) = 0;
    }
    VecN<N> dh = (a.C / dtau + a.K).fullPivLu().solve(-a.R);
    if (!dh.allFinite()) break;
    const double lim = 0.5 * std::max(a.h_min, M_.steps.sigma());
    if (dh.template lpNorm<Eigen::Infinity>() > lim) dh *= lim / dh.template lpNorm<Eigen::Infinity>();
    h += dh;
    if (o_.on_progress) o_.on_progress(std::min(0.2, 0.01 * (it + 1)), "settling the bushing");
  }
  return true;
}

// The temperatures of the settling steps at the settled state (the others
// get theirs turned from the nearest settling step, and their own from the
// first period), and the thermal shape they give; returns the largest change.
template <int N>
double Settling<N>::thermal_round(int round, VecN<N>& h, VecN<N>& h_start) {
  const double relax = round == 0 ? 1.0 : std::sqrt(o_.thermal_relaxation);
  double dT = 0;
  for (int s = stride_ - 1; s < nsteps_; s += stride_) {
    const StepEval<N>& Es = settled_[s];  // evaluated at the settled state
    typename ThermalState<N>::Thermals Ts;
    std::string msg;
    if (!Es.ok || !M_.thermal.solve(Es, M_.steps.contact_active(), Ts, &msg)) { dT = 0; break; }  // the march reports what fails
    dT = std::max(dT, M_.thermal.set(s, Ts, relax, M_.geometry));
    M_.shape.add_heat(Es, s, Ts, M_.geometry);
  }
  // a new thermal shape closes the gap in places: start the next settling
  // from the bushing lifted by the largest closure (no cell thinner than
  // before), and let the settling close it again
  double closure = 0;
  M_.shape.update(relax, M_.thermal.bushing_conductance(), M_.thermal.gear_conductance(), M_.geometry, &res_.metrics,
                  &closure);
  // both gaps' planes by the largest closure of either (on purpose: a lift
  // of both only opens the gaps, which the settling closes again)
  h.template head<3>() += Vec3::Constant(closure);
  if constexpr (N == 4) h[3] += closure;
  h_start = h;
  res_.metrics.thermal_updates++;
  res_.metrics.temperature_change_k = dT;
  if (o_.on_progress) o_.on_progress(0.2, "thermal settling, change " + std::to_string(dT) + " K");
  return dT;
}

// The other steps: from the nearest settling step, turned with the gear, then
// one quasi-static solve of their own at the settled state (its film alone:
// the energy equation needs no load derivatives).
template <int N>
void Settling<N>::temperatures_of_the_other_steps(const VecN<N>& h) {
  for (int s = 0; s < nsteps_; ++s)
    if ((s + 1) % stride_ != 0) M_.thermal.copy(s, settling_step_above(s), M_.geometry);
  for (int s = 0; s < nsteps_; ++s) {
    if ((s + 1) % stride_ == 0) continue;
    const StepEval<N> Es = M_.steps.eval(s, h, VecN<N>::Zero(), true, false);
    typename ThermalState<N>::Thermals Ts;
    std::string msg;
    if (!Es.ok || !M_.thermal.solve(Es, M_.steps.contact_active(), Ts, &msg)) break;  // the march reports what fails
    M_.thermal.set(s, Ts, 1.0, M_.geometry);
  }
}

// The settling computed the deformation of its steps only. The others start
// from the nearest settling step's, turned with the gear: a bushing bent open
// by ~10 um lets the rigid plane settle below zero at a corner, and a step
// marched from an undeformed face would find its gap closed there. With the
// thermal model on, the quasi-static thermal pass has already given each
// step one relaxed update from its undeformed face (its evaluations relax
// u); those steps keep it (handing them the neighbour's deformation instead
// was slower to a periodic state: Case 1B 100 bar 1000 rpm TEHD, 8 periods
// against 5). Steps that pass left without one (a thermal failure stops it)
// are handed over here, and their deformation iterated at the settled h.
template <int N>
void Settling<N>::deformation_of_the_other_steps(const VecN<N>& h) {
  for (int s = 0; s < nsteps_; ++s) {
    if ((s + 1) % stride_ == 0 || M_.deformation.has(s)) continue;
    const int below = s - 1;
    M_.deformation.copy(s, below >= 0 && M_.deformation.has(below) ? below : settling_step_above(s), M_.geometry);
    M_.deformation.reset_acceleration(s);
    bool pending = false;  // the last update has not been evaluated
    for (int it = 0; it < 8; ++it) {  // (h held: the Anderson map is u's alone)
      const StepEval<N> Es = M_.steps.eval(s, h, VecN<N>::Zero(), false);
      if (!Es.ok && M_.deformation.retreat(s)) continue;
      pending = false;
      if (!Es.ok || Es.deformation_change <= o_.ehd_tolerance_m) break;
      M_.deformation.accelerate(s, Es.u_new);
      pending = true;
    }
    if (pending) M_.deformation.undo_update(s);  // march from the last deformation that evaluated
  }
}

}  // namespace

template <int N>
bool settle(March<N>& M, VecN<N>& h, Result& res) {
  Settling<N> s(M, res);
  return s.run(h);
}

template bool settle<3>(March<3>&, VecN<3>&, Result&);
template bool settle<4>(March<4>&, VecN<4>&, Result&);

}  // namespace egm::march
