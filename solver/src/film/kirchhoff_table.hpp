#pragma once
// The Kirchhoff transform of the film solver (docs/model.md §4): with
// Psi(p) = int rho/mu dp the Poiseuille flux is -k grad Psi, so that the
// matrix depends on h only. One table per fluid and temperature.
#include <algorithm>
#include <cmath>
#include <vector>

#include "egm/fluid.hpp"

namespace egm::film {

// Kirchhoff transform Psi(p) = int_0^p rho/mu dp at one temperature: a table
// with exact end slopes, cubic Hermite between nodes, linear beyond.
// (The look-ups are inline: the film and JFO iterations call them per cell.)
class PsiTable {
 public:
  void build(const Fluid& f, double T, double p_hi, int n = 2048);
  double p_hi() const { return p0_ + dp_ * (psi_.size() - 1); }
  // dPsi/dp = rho/mu at p, interpolated from the nodes.
  // A NaN argument (a diverged iterate) gives NaN, never an index out of the table.
  double slope_at(double p) const {
    if (std::isnan(p)) return p;
    const int n = static_cast<int>(psi_.size()) - 1;
    const double x = std::clamp((p - p0_) / dp_, 0.0, static_cast<double>(n));
    const int k = std::min(n - 1, static_cast<int>(x));
    const double w = x - k;
    return (1 - w) * s_[k] + w * s_[k + 1];
  }
  double psi(double p) const {
    if (std::isnan(p)) return p;
    const int n = static_cast<int>(psi_.size()) - 1;
    if (p <= p0_) return psi_[0] + s_[0] * (p - p0_);
    if (p >= p_hi()) return psi_[n] + s_[n] * (p - p_hi());
    const int k = std::min(n - 1, static_cast<int>((p - p0_) / dp_));
    return hermite(k, (p - p0_ - k * dp_) / dp_);
  }
  // Inverse, by cubic Hermite on a uniform grid in Psi (built with the table).
  double p(double v) const {
    if (std::isnan(v)) return v;
    const int n = static_cast<int>(ip_.size()) - 1;
    if (v <= psi_.front()) return p0_ + (v - psi_.front()) / s_.front();
    if (v >= psi_.back()) return p_hi() + (v - psi_.back()) / s_.back();
    double t = (v - psi_.front()) / dq_;
    int k = std::min(n - 1, static_cast<int>(t));
    t -= k;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * ip_[k] + (t3 - 2 * t2 + t) * dq_ * is_[k] + (-2 * t3 + 3 * t2) * ip_[k + 1] +
           (t3 - t2) * dq_ * is_[k + 1];
  }
  // Exact inverse of the forward Hermite table (binary search + Newton).
  double p_exact(double v) const;

 private:
  void build_inverse();
  double hermite(int k, double t) const {
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * psi_[k] + (t3 - 2 * t2 + t) * dp_ * s_[k] + (-2 * t3 + 3 * t2) * psi_[k + 1] +
           (t3 - t2) * dp_ * s_[k + 1];
  }
  double hermite_dt(int k, double t) const {
    const double t2 = t * t;
    return (6 * t2 - 6 * t) * psi_[k] + (3 * t2 - 4 * t + 1) * dp_ * s_[k] + (-6 * t2 + 6 * t) * psi_[k + 1] +
           (3 * t2 - 2 * t) * dp_ * s_[k + 1];
  }
  double p0_ = 0, dp_ = 1, dq_ = 1;
  std::vector<double> psi_, s_, ip_, is_;
};

// Tables are the same for every solve with the same fluid, temperature and
// range (the march solves thousands): a small per-thread cache.
PsiTable cached_table(const Fluid& f, double T, double p_hi);

}  // namespace egm::film
