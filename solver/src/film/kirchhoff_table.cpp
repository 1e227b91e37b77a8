// The Kirchhoff table Psi(p) = int rho/mu dp (docs/model.md §4): see kirchhoff_table.hpp.
#include "film/kirchhoff_table.hpp"

namespace egm::film {

void PsiTable::build(const Fluid& f, double T, double p_hi, int n) {
  p0_ = 0;
  dp_ = (p_hi - p0_) / n;
  psi_.resize(n + 1);
  s_.resize(n + 1);
  auto slope = [&](double p) { return f.density_kg_per_m3(p, T) / f.viscosity_pa_s(p, T); };
  s_[0] = slope(p0_);
  psi_[0] = 0;
  for (int k = 0; k < n; ++k) {
    const double a = p0_ + k * dp_;
    s_[k + 1] = slope(a + dp_);
    psi_[k + 1] = psi_[k] + dp_ / 6 * (s_[k] + 4 * slope(a + 0.5 * dp_) + s_[k + 1]);  // Simpson
  }
  build_inverse();
}

double PsiTable::p_exact(double v) const {
  if (std::isnan(v)) return v;
  const int n = static_cast<int>(psi_.size()) - 1;
  if (v <= psi_[0]) return p0_ + (v - psi_[0]) / s_[0];
  if (v >= psi_[n]) return p_hi() + (v - psi_[n]) / s_[n];
  const int k = static_cast<int>(std::upper_bound(psi_.begin(), psi_.end(), v) - psi_.begin()) - 1;
  double t = (v - psi_[k]) / (psi_[k + 1] - psi_[k]);
  for (int it = 0; it < 6; ++it) {  // Newton on the Hermite cubic
    const double f = hermite(k, t) - v;
    const double df = hermite_dt(k, t);
    t = std::clamp(t - f / df, 0.0, 1.0);
  }
  return p0_ + (k + t) * dp_;
}

void PsiTable::build_inverse() {
  const int n = static_cast<int>(psi_.size()) - 1;
  dq_ = (psi_.back() - psi_.front()) / n;
  ip_.resize(n + 1);
  is_.resize(n + 1);
  for (int j = 0; j <= n; ++j) {
    const double v = psi_.front() + j * dq_;
    ip_[j] = j == 0 ? p0_ : (j == n ? p_hi() : p_exact(v));
    // dp/dPsi = 1 / (dPsi/dp), the forward slope interpolated at p
    const double x = (ip_[j] - p0_) / dp_;
    const int k = std::clamp(static_cast<int>(x), 0, n - 1);
    const double w = x - k;
    is_[j] = 1.0 / ((1 - w) * s_[k] + w * s_[k + 1]);
  }
}

PsiTable cached_table(const Fluid& f, double T, double p_hi) {
  struct Entry { FluidKind kind; double T, p_hi, rho, mu, beta, p0; PsiTable table; };
  thread_local std::vector<Entry> cache;
  for (const Entry& e : cache)
    if (e.kind == f.kind && e.T == T && e.p_hi == p_hi && e.rho == f.constant_density_kg_per_m3 &&
        e.mu == f.constant_viscosity_pa_s && e.beta == f.constant_bulk_modulus_pa &&
        e.p0 == f.constant_reference_pressure_pa)
      return e.table;
  PsiTable t;
  t.build(f, T, p_hi);
  if (cache.size() >= 16) cache.erase(cache.begin());
  cache.push_back({f.kind, T, p_hi, f.constant_density_kg_per_m3, f.constant_viscosity_pa_s, f.constant_bulk_modulus_pa,
                   f.constant_reference_pressure_pa, t});
  return t;
}

}  // namespace egm::film
