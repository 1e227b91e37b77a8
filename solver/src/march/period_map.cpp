#include "march/period_map.hpp"

#include <algorithm>
#include <limits>

namespace egm::march {

// Levenberg-Marquardt-regularised Newton step: along nearly neutral
// directions of the period map (B ~ 0: the bushing drifts for many periods,
// e.g. with a low-viscosity fluid) it falls back to a damped plain march
// instead of an unbounded correction.
template <int N>
typename PeriodMap<N>::Vec PeriodMap<N>::correction(const Vec& G, const Vec& h_start, const Mat& monodromy,
                                                   int version) {
  B_ = monodromy - Mat::Identity();
  if (marched_ && version == last_version_) {
    const Vec ds = h_start - last_start_, dG = G - last_G_;
    if (ds.squaredNorm() > 0) B_ += (dG - B_ * ds) * ds.transpose() / ds.squaredNorm();
  }
  marched_ = true;
  last_start_ = h_start;
  last_G_ = G;
  last_version_ = version;
  const double mu = lm_damping_ * std::max(B_.norm(), 1e-12);
  Vec step = (B_.transpose() * B_ + mu * mu * Mat::Identity()).ldlt().solve(-B_.transpose() * G);
  if (!step.allFinite()) step = G;  // plain march
  return step;
}

// The damping adapts as in Levenberg-Marquardt: it shrinks (down to 1e-3
// |B|) while the corrections keep reducing |G| through the same map, and is
// restored (0.05 |B|) when one does not, so that a slowly settling neutral
// direction is followed at a growing pace. The line search compares only
// periods marched with the same fields: an update changes the map, and the
// residuals of two maps do not compare.
template <int N>
typename PeriodMap<N>::Vec PeriodMap<N>::next_start(const Vec& G, const Vec& h_start, Vec step, double hbar,
                                                   int version) {
  const double gnorm = G.template lpNorm<Eigen::Infinity>();
  if (gnorm > accepted_gnorm_ && halvings_ < 2 && version == accepted_version_) {
    ++halvings_;
    lm_damping_ = kLmDamping;
    accepted_step_ *= 0.5;
    return accepted_start_ + accepted_step_;
  }
  if (version == accepted_version_ && gnorm < 0.9 * accepted_gnorm_)
    lm_damping_ = std::max(kLmDampingMin, 0.3 * lm_damping_);
  else
    lm_damping_ = kLmDamping;
  halvings_ = 0;
  accepted_gnorm_ = gnorm;
  accepted_version_ = version;
  accepted_start_ = h_start;
  // never much further than the march itself went (a strongly contracting
  // period map makes the step the plain march h_start <- h_end)
  const double lim = std::max(0.5 * hbar, 1.5 * G.template lpNorm<Eigen::Infinity>());
  if (step.template lpNorm<Eigen::Infinity>() > lim) step *= lim / step.template lpNorm<Eigen::Infinity>();
  accepted_step_ = step;
  return h_start + step;
}

template class PeriodMap<3>;
template class PeriodMap<4>;

}  // namespace egm::march
