// Asperity contact laws (docs/model.md §8; seed §3.1.4-3.1.6, Eqs. 3.10-3.26).
//
// Greenwood & Tripp, "The contact of two nominally flat rough surfaces",
// Proc. IMechE 185 (1970) 625-633:
//   p_c = K' E* F_5/2(H),  a_r/a_nom = pi^2 (eta beta sigma)^2 F_2(H),  H = h/sigma,
//   K' = (16 sqrt2 / 15) pi (eta beta sigma)^2 sqrt(sigma/beta).
// The elastic-plastic law replaces GT's Hertzian asperity-pair law by the
// Zhao-Maietta-Chang one (J. Tribol. 122 (2000) 86-93) inside the same
// GT integral, with the yield onset of Chang-Etsion-Bogy (J. Tribol. 109
// (1987) 257-263); see ElasticPlasticLaw below.
#include "egm/contact.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "egm/input_error.hpp"

namespace egm {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInvSqrt2Pi = 0.398942280401432677939946059934;  // 1/sqrt(2 pi)

// Standard normal density and upper tail Q(x) = P(X > x).
double phi(double x) { return kInvSqrt2Pi * std::exp(-0.5 * x * x); }
double upper_tail(double x) { return 0.5 * std::erfc(x / std::numbers::sqrt2); }

// exp(-x^2/2) underflows (< DBL_MIN) past |x| ~ 37.5; beyond 39 every
// Gaussian weight below is exactly 0 in double.
constexpr double kGaussCut = 39.0;

// ---------------------------------------------------------------------------
// Adaptive Gauss-Kronrod (7-15) quadrature, global subdivision of the
// interval with the largest error estimate (QUADPACK QAG strategy, Piessens
// et al. 1983). Error estimate |K15 - G7| (conservative for smooth f).
struct Quadrature {
  double value = 0, error = 0;
};

constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg = {  // at kXgk[1], kXgk[3], kXgk[5], kXgk[7]
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

template <class F>
Quadrature gk15(const F& f, double a, double b) {
  const double c = 0.5 * (a + b), hw = 0.5 * (b - a);
  const double fc = f(c);
  double k = kWgk[7] * fc, g = kWg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double dx = hw * kXgk[i];
    const double s = f(c - dx) + f(c + dx);
    k += kWgk[i] * s;
    if (i % 2 == 1) g += kWg[i / 2] * s;
  }
  return {k * hw, std::abs((k - g) * hw)};
}

// Integral of f over [a, b] to max(abs_tol, rel_tol |I|); at most max_parts pieces.
template <class F>
double integrate(const F& f, double a, double b, double rel_tol = 1e-13, double abs_tol = 0.0,
                 int max_parts = 4000) {
  if (!(b > a)) return 0.0;
  struct Part {
    double a, b, value, error;
    bool operator<(const Part& o) const { return error < o.error; }
  };
  std::priority_queue<Part> parts;
  Quadrature q = gk15(f, a, b);
  parts.push({a, b, q.value, q.error});
  double total = q.value, err = q.error;
  for (int n = 1; n < max_parts; ++n) {
    if (err <= std::max(abs_tol, rel_tol * std::abs(total))) break;
    const Part p = parts.top();
    const double m = 0.5 * (p.a + p.b);
    if (!(m > p.a && m < p.b)) break;  // interval exhausted in double
    parts.pop();
    const Quadrature l = gk15(f, p.a, m), r = gk15(f, m, p.b);
    total += l.value + r.value - p.value;
    err += l.error + r.error - p.error;
    parts.push({p.a, m, l.value, l.error});
    parts.push({m, p.b, r.value, r.error});
  }
  // Re-sum to shed the round-off of the running updates.
  double s = 0;
  while (!parts.empty()) { s += parts.top().value; parts.pop(); }
  return s;
}

// Integral of f over [a, b] split at the given interior points (kinks, peaks).
template <class F>
double integrate_pieces(const F& f, double a, double b, std::vector<double> cuts) {
  cuts.push_back(a);
  cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  double s = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double lo = std::clamp(cuts[i], a, b), hi = std::clamp(cuts[i + 1], a, b);
    s += integrate(f, lo, hi);
  }
  return s;
}

// F_5/2(l) for l <= 0 by quadrature of the defining integral with s = l + u^2:
//   F_5/2(l) = int_0^inf 2 u^6 phi(l + u^2) du  (smooth in u; the integrand
// peaks at u = sqrt(-l), cut where |l + u^2| > 39 and phi underflows).
double F52_quadrature(double l) {
  const double u_lo = std::sqrt(std::max(0.0, -l - kGaussCut));
  const double u_hi = std::sqrt(kGaussCut - l);
  const auto f = [l](double u) {
    const double u2 = u * u;
    return 2.0 * u2 * u2 * u2 * phi(l + u2);
  };
  return integrate_pieces(f, u_lo, u_hi, {std::sqrt(std::max(0.0, -l))});
}

// Closed form F_5/2 for l > 0 (Greenwood & Tripp 1970), x = l^2/4:
//   F = (1/(8 sqrt pi)) l^(3/2) e^-x [ (2l^2+3) K_3/4(x) - (2l^2+5) K_1/4(x) ].
// Both K_nu(x) ~ sqrt(pi/2x) e^-x, so e^-x K_nu(x) ~ e^-(l^2/2): each factor
// stays representable as long as the product does (x <= 350 for l <= 37.5);
// the bracket cancels to ~ K l^-4 (relative loss ~ l^6 eps, 3e-11 at l = 8).
double F52_closed(double l) {
  const double x = 0.25 * l * l;
  const double e = std::exp(-x);
  const double k34 = std::cyl_bessel_k(0.75, x), k14 = std::cyl_bessel_k(0.25, x);
  const double l2 = l * l;
  const double bracket = (2.0 * l2 + 3.0) * (e * k34) - (2.0 * l2 + 5.0) * (e * k14);
  return l * std::sqrt(l) * bracket / (8.0 * std::sqrt(kPi));
}

// Below this l the closed form's K_nu(l^2/4) is evaluated at tiny arguments;
// there we use the quadrature (which is also what l = 0 uses).
constexpr double kF52SmallL = 1e-3;
// Past this l, F_5/2 < 1e-300: return 0 (the bracket's cancellation error
// there would be ~ l^6 eps ~ 1e-6 relative, and the value is far below any
// physical pressure).
constexpr double kUnderflowL = 37.0;

// ---------------------------------------------------------------------------
void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("contact: " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void check_common(const ContactParams& p) {
  require(std::isfinite(p.sigma_m) && p.sigma_m > 0,
          "sigma_m (composite RMS roughness) must be > 0 m, got " + num(p.sigma_m));
  require(std::isfinite(p.composite_modulus_pa) && p.composite_modulus_pa > 0,
          "composite_modulus_pa (E*) must be > 0 Pa, got " + num(p.composite_modulus_pa));
}

// A table law's rows (input/src/contact_table.cpp reads them from a file and
// checks each row there, naming its line; this is the law's own check).
void check_table(const ContactTable& t) {
  require(t.h_over_sigma.size() >= 2 && t.p_over_estar.size() == t.h_over_sigma.size() &&
              t.area_fraction.size() == t.h_over_sigma.size(),
          "model \"table\" needs at least 2 rows of h_over_sigma, p_over_Estar, area_fraction (table_csv)");
  for (std::size_t k = 0; k < t.h_over_sigma.size(); ++k) {
    require(std::isfinite(t.h_over_sigma[k]) && (k == 0 || t.h_over_sigma[k] > t.h_over_sigma[k - 1]),
            "table: h_over_sigma must be finite and increase strictly");
    require(t.p_over_estar[k] >= 0 && t.p_over_estar[k] <= 1, "table: p_over_Estar must be in [0, 1]");
    require(t.area_fraction[k] >= 0 && t.area_fraction[k] <= 1, "table: area_fraction must be in [0, 1]");
  }
}

void check_asperities(const ContactParams& p) {
  require(std::isfinite(p.eta_beta_sigma) && p.eta_beta_sigma > 0,
          "eta_beta_sigma must be > 0 (typical 0.03-0.05), got " + num(p.eta_beta_sigma));
  require(std::isfinite(p.sigma_over_beta) && p.sigma_over_beta > 0,
          "sigma_over_beta must be > 0 (typical 1e-3 to 1e-2), got " + num(p.sigma_over_beta));
}

// ---------------------------------------------------------------------------
// Greenwood-Tripp (elastic), docs/model.md §8.
class GreenwoodTrippLaw : public ContactLaw {
 public:
  explicit GreenwoodTrippLaw(const ContactParams& p)
      : sigma_(p.sigma_m), estar_(p.composite_modulus_pa),
        kprime_(16.0 * std::numbers::sqrt2 / 15.0 * kPi * p.eta_beta_sigma * p.eta_beta_sigma *
                std::sqrt(p.sigma_over_beta)),
        karea_(kPi * kPi * p.eta_beta_sigma * p.eta_beta_sigma) {}

  ContactState at(double h_m) const override {
    const double H = h_m / sigma_;
    ContactState s;
    s.pressure_pa = kprime_ * estar_ * greenwood_tripp_F52(H);
    s.area_fraction = std::min(1.0, karea_ * greenwood_tripp_F2(H));
    return s;
  }
  std::string name() const override { return "greenwood_tripp"; }
  double composite_modulus_pa() const override { return estar_; }

 private:
  double sigma_, estar_, kprime_, karea_;
};

// ---------------------------------------------------------------------------
// Elastic-plastic law: Greenwood-Tripp's asperity-pair integral with the
// Zhao-Maietta-Chang (ZMC, 2000) single-asperity law in place of Hertz.
//
// GT's structure. Two summits of radius beta (pair radius R = beta/2), lateral
// offset r, combined height z above the other mean plane: interference
// w = z - h - r^2/(4 beta). Integrating a pair load P(w) over the offset,
// int P(delta - r^2/(4beta)) 2 pi r dr = 4 pi beta int_0^delta P(x) dx, and then
// over Gaussian z (std sigma) and swapping the order:
//   p_c = 4 pi eta^2 beta sigma int_0^inf P(sigma t) Q(H + t) dt,
//   a_r/a_nom = 4 pi eta^2 beta sigma int_0^inf A(sigma t) Q(H + t) dt,
// Q the upper normal tail. With Hertz, P = (4/3) E* R^1/2 w^3/2 and
// A = pi R w, this is exactly K' E* F_5/2(H) and pi^2 (eta beta sigma)^2 F_2(H)
// (the constants of docs/model.md §8), so in normalised form
//   p_c = K' E* (5/2) int_0^inf q_P(t) Q(H+t) dt,   q_P = P / ((4/3) E* R^1/2 sigma^3/2),
//   a_r = pi^2 (eta beta sigma)^2 2 int_0^inf q_A(t) Q(H+t) dt,   q_A = A / (pi R sigma),
// with q_P = t^3/2, q_A = t for Hertz.
//
// ZMC pair law (their Eqs. for the three regimes), t = w/sigma:
//   t <= t1 (elastic):        Hertz.
//   t1 < t < t2 = 54 t1:      A = pi R w (1 - 2 x^3 + 3 x^2), x = (t - t1)/(t2 - t1);
//                             mean pressure p_m = H - H (1 - Km) ln(t2/t)/ln(t2/t1).
//   t >= t2 (fully plastic):  A = 2 pi R w, p_m = H.
// Yield onset from Chang-Etsion-Bogy (CEB 1987): the Hertz peak pressure
// reaches K H, K = 0.454 + 0.41 nu, i.e. w1 = (pi K H / (2 E*))^2 R. ZMC write
// the onset through the mean pressure Km H; we take Km = (2/3) K (Hertz mean
// = 2/3 peak) so that the load is continuous at w1 (and at w2 by construction).
// t2/t1 = 54 is ZMC's value (full plasticity at ~400x the inception load,
// Johnson 1985). H: hardness of the softer surface.
//
// As H -> inf, t1 -> inf and the law is GT exactly (the code returns GT when
// t1 lies past the last non-zero Gaussian weight). Caps: p_c <= H, a_r <= 1;
// in the fully plastic limit p_c = H a_r exactly, so the two caps agree.
class ElasticPlasticLaw : public ContactLaw {
 public:
  explicit ElasticPlasticLaw(const ContactParams& p)
      : gt_(p), sigma_(p.sigma_m), estar_(p.composite_modulus_pa), hard_(p.hardness_pa),
        kprime_(16.0 * std::numbers::sqrt2 / 15.0 * kPi * p.eta_beta_sigma * p.eta_beta_sigma *
                std::sqrt(p.sigma_over_beta)),
        karea_(kPi * kPi * p.eta_beta_sigma * p.eta_beta_sigma) {
    const double K = 0.454 + 0.41 * p.poisson_ratio;
    km_ = 2.0 / 3.0 * K;
    hn_ = hard_ / estar_;
    rho_ = std::sqrt(0.5 / p.sigma_over_beta);  // sqrt(R / sigma), R = beta / 2
    const double a = kPi * K * hn_ / 2.0;
    t1_ = a * a * rho_ * rho_;  // w1 / sigma
    t2_ = 54.0 * t1_;
    log_ratio_ = std::log(54.0);
  }

  ContactState at(double h_m) const override {
    const double H = h_m / sigma_;
    if (std::isnan(H)) return {H, H};
    const double t_hi = kGaussCut - H;  // Q(H + t) == 0 in double beyond
    ContactState s;
    if (!(t1_ < t_hi)) {
      s = gt_.at(h_m);  // purely elastic wherever the Gaussian weight is non-zero
    } else {
      const auto Q = [H](double t) { return upper_tail(H + t); };
      // Elastic part, t in [0, t1], with t = u^2 (smooth integrand).
      const double u1 = std::sqrt(t1_);
      const std::vector<double> ucut = {H < 0 ? std::sqrt(-H) : 0.0};
      const double el_p = integrate_pieces(
          [&](double u) { const double u2 = u * u; return 2.0 * u2 * u2 * Q(u2); }, 0.0, u1, ucut);
      const double el_a = integrate_pieces(
          [&](double u) { const double u2 = u * u; return 2.0 * u2 * u * Q(u2); }, 0.0, u1, ucut);
      // Elastic-plastic and plastic parts, t in [t1, t_hi].
      const std::vector<double> cuts = {t2_, -H};
      const double pl_p = integrate_pieces([&](double t) { return q_p(t) * Q(t); }, t1_, t_hi, cuts);
      const double pl_a = integrate_pieces([&](double t) { return q_a(t) * Q(t); }, t1_, t_hi, cuts);
      s.pressure_pa = kprime_ * estar_ * 2.5 * (el_p + pl_p);
      s.area_fraction = karea_ * 2.0 * (el_a + pl_a);
    }
    s.pressure_pa = std::min(s.pressure_pa, hard_);
    s.area_fraction = std::min(s.area_fraction, 1.0);
    return s;
  }
  std::string name() const override { return "elastic_plastic"; }
  double composite_modulus_pa() const override { return estar_; }

 private:
  // ZMC area factor 1 - 2x^3 + 3x^2 between t1 and t2 (1 -> 2, C1 at both ends).
  double area_factor(double t) const {
    if (t >= t2_) return 2.0;
    const double x = (t - t1_) / (t2_ - t1_);
    return 1.0 + x * x * (3.0 - 2.0 * x);
  }
  // Mean pressure / H: Km at t1 rising logarithmically to 1 at t2.
  double mean_pressure_factor(double t) const {
    if (t >= t2_) return 1.0;
    return 1.0 - (1.0 - km_) * std::log(t2_ / t) / log_ratio_;
  }
  // Normalised pair load and area for t >= t1 (see the class comment):
  // q_P = (3 pi / 4) (p_m / E*) sqrt(R/sigma) q_A, q_A = t * area_factor.
  double q_a(double t) const { return t * area_factor(t); }
  double q_p(double t) const { return 0.75 * kPi * hn_ * mean_pressure_factor(t) * rho_ * q_a(t); }

  GreenwoodTrippLaw gt_;
  double sigma_, estar_, hard_, kprime_, karea_;
  double km_ = 0, hn_ = 0, rho_ = 0, t1_ = 0, t2_ = 0, log_ratio_ = 0;
};

// ---------------------------------------------------------------------------
// Tabulated law: CSV with a header naming h_over_sigma, p_over_Estar and
// area_fraction (any order, extra columns ignored), rows with h_over_sigma
// strictly increasing, p_over_Estar in [0, 1], area_fraction in [0, 1].
// Linear interpolation; below the first row the first row holds, above the
// last the last (which should be ~0). '#' lines and blank lines are skipped.
class TableLaw : public ContactLaw {
 public:
  TableLaw(const ContactParams& p)
      : sigma_(p.sigma_m), estar_(p.composite_modulus_pa), path_(p.table_path), t_(p.table) {}

  ContactState at(double h_m) const override {
    const std::vector<double>&hs_ = t_.h_over_sigma, &ps_ = t_.p_over_estar, &as_ = t_.area_fraction;
    const double s = h_m / sigma_;
    if (std::isnan(s)) return {s, s};
    ContactState c;
    if (s <= hs_.front()) {
      c = {estar_ * ps_.front(), as_.front()};
    } else if (s >= hs_.back()) {
      c = {estar_ * ps_.back(), as_.back()};
    } else {
      const std::size_t k = std::upper_bound(hs_.begin(), hs_.end(), s) - hs_.begin();  // hs_[k-1] <= s < hs_[k]
      const double w = (s - hs_[k - 1]) / (hs_[k] - hs_[k - 1]);
      c.pressure_pa = estar_ * ((1 - w) * ps_[k - 1] + w * ps_[k]);
      c.area_fraction = (1 - w) * as_[k - 1] + w * as_[k];
    }
    return c;
  }
  std::string name() const override { return "table(" + path_ + ")"; }
  double composite_modulus_pa() const override { return estar_; }

 private:
  double sigma_, estar_;
  std::string path_;
  ContactTable t_;
};

}  // namespace

// ---------------------------------------------------------------------------
// F_2 closed form: integrating (s - l)^2 phi(s) over [l, inf) term by term
// (int s^2 phi = l phi(l) + Q(l), int s phi = phi(l)) gives
//   F_2(l) = (l^2 + 1) Q(l) - l phi(l),  Q(l) = erfc(l/sqrt2)/2,
// which holds for every real l (no quadrature needed for l <= 0, where both
// terms are positive). For l > 0 the two terms cancel to ~2 phi(l)/l^3
// (relative loss ~ l^4 eps / 2, 2e-13 at l = 8).
double greenwood_tripp_F2(double l) {
  if (std::isnan(l)) return l;
  if (l > kUnderflowL) return 0.0;
  return (l * l + 1.0) * upper_tail(l) - l * phi(l);
}

double greenwood_tripp_F52(double l) {
  if (std::isnan(l)) return l;
  if (l > kUnderflowL) return 0.0;
  if (l < kF52SmallL) return F52_quadrature(l);
  return F52_closed(l);
}

std::unique_ptr<ContactLaw> make_contact_law(const ContactParams& p) {
  if (p.model == "greenwood_tripp") {
    check_common(p);
    check_asperities(p);
    return std::make_unique<GreenwoodTrippLaw>(p);
  }
  if (p.model == "elastic_plastic") {
    check_common(p);
    check_asperities(p);
    require(std::isfinite(p.hardness_pa) && p.hardness_pa > 0,
            "hardness_pa (of the softer surface) must be > 0 Pa for model \"elastic_plastic\", got " +
                num(p.hardness_pa));
    require(std::isfinite(p.poisson_ratio) && p.poisson_ratio >= 0 && p.poisson_ratio < 0.5,
            "poisson_ratio must be in [0, 0.5) for model \"elastic_plastic\", got " + num(p.poisson_ratio));
    return std::make_unique<ElasticPlasticLaw>(p);
  }
  if (p.model == "table") {
    check_common(p);
    check_table(p.table);
    return std::make_unique<TableLaw>(p);
  }
  throw InputError("contact: unknown contact model '" + p.model +
                   "'. Valid contact models are: greenwood_tripp elastic_plastic table");
}

// ---------------------------------------------------------------------------
ContactField contact_field(const StructuredGrid& g, const std::vector<char>& include,
                           const std::vector<double>& area_m2, const std::vector<double>& h_m,
                           const std::vector<double>& u_xi, const std::vector<double>& u_eta,
                           const ContactLaw& law, double friction_coefficient) {
  const std::size_t n = static_cast<std::size_t>(g.cells());
  const auto check = [n](const std::vector<double>& v, const char* what) {
    if (v.size() != n)
      throw std::invalid_argument(std::string("egm::contact_field: ") + what + " has " + std::to_string(v.size()) +
                                  " values, the grid has " + std::to_string(n) + " cells");
  };
  if (include.size() != n)
    throw std::invalid_argument("egm::contact_field: include has " + std::to_string(include.size()) +
                                " values, the grid has " + std::to_string(n) + " cells");
  check(area_m2, "area_m2");
  check(h_m, "h_m");
  check(u_xi, "u_xi");
  check(u_eta, "u_eta");

  // A cell is "in contact" where p_c > 1e-9 E*: GT with eta beta sigma = 0.04,
  // sigma/beta = 0.01 crosses this near h/sigma ~ 4.3, so the count is the
  // region where contact carries any load, not round-off of the tail.
  const double threshold = 1e-9 * law.composite_modulus_pa();
  const double mu = friction_coefficient;
  ContactField f;
  f.pressure_pa.assign(n, 0.0);
  f.area_fraction.assign(n, 0.0);
  f.tau_xi_pa.assign(n, 0.0);
  f.tau_eta_pa.assign(n, 0.0);
  f.heat_w_per_m2.assign(n, 0.0);
  const int nx = g.n_xi();
  double area_all = 0, area_contact = 0, fx = 0, fy = 0;
  for (std::size_t c = 0; c < n; ++c) {
    if (!include[c]) continue;
    const ContactState s = law.at(h_m[c]);
    const double dA = area_m2[c];
    f.pressure_pa[c] = s.pressure_pa;
    f.area_fraction[c] = s.area_fraction;
    // Coulomb friction opposing the sliding of surface 1 (seed 3.26).
    const double speed = std::hypot(u_xi[c], u_eta[c]);
    if (speed > 0) {
      f.tau_xi_pa[c] = -mu * s.pressure_pa * u_xi[c] / speed;
      f.tau_eta_pa[c] = -mu * s.pressure_pa * u_eta[c] / speed;
    }
    f.heat_w_per_m2[c] = mu * s.pressure_pa * speed;
    // Force and its point (seed 3.21-3.23, p_c nominal), coordinates as in film_force.
    const int i = static_cast<int>(c) % nx, j = static_cast<int>(c) / nx;
    double x = g.xi_c(i), y = g.eta_c(j);
    if (g.coords == Coords::Polar) { const double r = x; x = r * std::cos(y); y = r * std::sin(y); }
    const double dF = s.pressure_pa * dA;
    f.force_n += dF;
    fx += dF * x;
    fy += dF * y;
    f.friction_power_w += f.heat_w_per_m2[c] * dA;
    area_all += dA;
    if (s.pressure_pa > threshold) area_contact += dA;
  }
  if (f.force_n != 0) { f.x_m = fx / f.force_n; f.y_m = fy / f.force_n; }
  f.contact_area_fraction = area_all > 0 ? area_contact / area_all : 0.0;
  return f;
}

}  // namespace egm
