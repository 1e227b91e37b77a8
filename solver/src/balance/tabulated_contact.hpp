#pragma once
// The asperity contact law tabulated in H = h / sigma, with its slope: the
// march evaluates it at every film cell of every step (docs/model.md §8),
// any law behind the ContactLaw interface at the cost of a table lookup.
#include <algorithm>
#include <cmath>
#include <vector>

#include "egm/contact.hpp"

namespace egm::march {

class TabulatedContact {
 public:
  TabulatedContact() = default;
  TabulatedContact(const ContactLaw& law, double sigma_m);
  bool active() const { return sigma_ > 0 && !p_.empty(); }
  // pressure (Pa), d pressure / d h (Pa/m) and area fraction at the nominal
  // gap h (m); inline: it runs at every film cell of every evaluation
  void at(double h, double* p, double* dpdh, double* area) const {
    const double H = h / sigma_;
    if (H >= kHmax) { *p = *dpdh = *area = 0; return; }
    double t = (H - h0_) / dH_;
    int k = static_cast<int>(std::floor(t));
    if (k < 0) k = 0;  // below -4 sigma: extrapolate linearly
    if (k > kN - 2) k = kN - 2;
    t -= k;
    *p = p_[k] + t * (p_[k + 1] - p_[k]);
    *dpdh = (p_[k + 1] - p_[k]) / (dH_ * sigma_);
    *area = std::clamp(a_[k] + t * (a_[k + 1] - a_[k]), 0.0, 1.0);
  }

 private:
  static constexpr int kN = 4001;
  static constexpr double kHmax = 8.0;  // no contact beyond 8 sigma
  double sigma_ = 0, h0_ = 0, dH_ = 1;
  std::vector<double> p_, a_;
};

}  // namespace egm::march
