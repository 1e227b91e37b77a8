// Patir-Cheng flow and shear factors for isotropic Gaussian surfaces and the
// gap compliance h_T (docs/model.md §4; seed Appendix B corrected; Patir & Cheng
// 1978 ASME J. Lubr. Technol. 100:12-17, 1979 101:220-229; Wu & Zheng 1989).
#include "egm/flow_factors.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace egm::flow {
namespace {

// The fits are invalid below H = 0.5: hold them at their H = 0.5 values.
// NaN passes through (comparison is false) so bad input stays visible.
double held(double H) { return H < kMinValidH ? kMinValidH : H; }

void check_sigma(double sigma_m, const char* what) {
  if (!(sigma_m >= 0.0)) {
    std::ostringstream msg;
    msg << "egm::flow::" << what << ": roughness sigma must be >= 0 m, got " << sigma_m;
    throw std::invalid_argument(msg.str());
  }
}

// phi_f for H > 3, z = H/3 > 1:
//   (35/32) z [ (1 - z^2)^3 ln((z+1)/(z-1)) + (z/15)(66 + z^2 (30 z^2 - 80)) ].
// The two terms are each ~2 z^5 and cancel, so for z >= 5 use the large-z
// series in w = 1/z (exact Taylor expansion of the same expression):
//   1 + w^2/9 + w^4/33 + 5w^6/429 + 7w^8/1287 + 7w^10/2431 + 7w^12/4199
//     + w^14/969 + 5w^16/7429 + O(w^18)   (truncation < 1e-16 for z >= 5).
double phi_f_upper(double z) {
  if (z >= 5.0) {
    const double w2 = 1.0 / (z * z);
    constexpr double c[] = {1.0,          1.0 / 9.0,    1.0 / 33.0,  5.0 / 429.0, 7.0 / 1287.0,
                            7.0 / 2431.0, 7.0 / 4199.0, 1.0 / 969.0, 5.0 / 7429.0};
    double s = 0.0;
    for (int i = 8; i >= 0; --i) s = s * w2 + c[i];
    return s;  // z = inf -> w2 = 0 -> 1, the smooth limit
  }
  const double one_m_z2 = 1.0 - z * z;
  const double log_term = std::log1p(2.0 / (z - 1.0));  // ln((z+1)/(z-1))
  return (35.0 / 32.0) * z *
         (one_m_z2 * one_m_z2 * one_m_z2 * log_term +
          (z / 15.0) * (66.0 + z * z * (30.0 * z * z - 80.0)));
}

// phi_f for H <= 3, z = H/3 <= 1:
//   (35/32) z [ (1 - z^2)^3 ln((z+1)/eps*)
//               + (1/60)(-55 + z(132 + z(345 + z(-160 + z(-405 + z(60 + 147 z)))))) ].
// At z = 1 both branches give 7/6 with slope d phi_f/dH = -7/36 (C1 join).
double phi_f_lower(double z, double eps_star) {
  const double one_m_z2 = 1.0 - z * z;
  const double poly = -55.0 + z * (132.0 + z * (345.0 + z * (-160.0 + z * (-405.0 + z * (60.0 + 147.0 * z)))));
  return (35.0 / 32.0) * z *
         (one_m_z2 * one_m_z2 * one_m_z2 * std::log((z + 1.0) / eps_star) + poly / 60.0);
}

}  // namespace

double phi_x(double H) {
  H = held(H);
  return 1.0 - 0.90 * std::exp(-0.56 * H);
}

double Phi_s(double H) {
  H = held(H);
  if (H <= 5.0) return 1.899 * std::pow(H, 0.98) * std::exp(-0.92 * H + 0.05 * H * H);
  return 1.126 * std::exp(-0.25 * H);
}

double phi_f(double H, double eps_star) {
  if (!(eps_star > 0.0)) {
    std::ostringstream msg;
    msg << "egm::flow::phi_f: eps* must be > 0, got " << eps_star;
    throw std::invalid_argument(msg.str());
  }
  H = held(H);
  const double z = H / 3.0;
  return H <= 3.0 ? phi_f_lower(z, eps_star) : phi_f_upper(z);
}

double phi_f(double H) { return phi_f(H, kPhiFEpsStar); }

double phi_fp(double H) {
  H = held(H);
  // The fit is slightly negative at the hold (-0.0065 at H = 0.5): clipped at 0.
  return std::fmax(0.0, 1.0 - 1.40 * std::exp(-0.66 * H));
}

double Phi_fs(double H) {
  H = held(H);
  if (H <= 7.0) return 11.1 * std::pow(H, 2.31) * std::exp(-2.38 * H + 0.11 * H * H);
  return 0.0;
}

double gap_compliance_hT(double h_m, double sigma_m) {
  check_sigma(sigma_m, "gap_compliance_hT");
  if (sigma_m == 0.0) return std::fmax(h_m, 0.0);
  const double H = h_m / sigma_m;
  // (h/2)(1 + erf(H/sqrt2)) written with erfc to stay accurate for H << 0.
  return 0.5 * h_m * std::erfc(-H / std::numbers::sqrt2) +
         sigma_m * (0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2) * std::exp(-0.5 * H * H);
}

double phi_c(double h_m, double sigma_m) {
  check_sigma(sigma_m, "phi_c");
  if (sigma_m == 0.0) return h_m > 0.0 ? 1.0 : (h_m < 0.0 ? 0.0 : 0.5);
  return 0.5 * std::erfc(-(h_m / sigma_m) / std::numbers::sqrt2);
}

double phi_x_slope(double H) {
  if (std::isnan(H)) return H;  // bad input stays visible
  if (H < kMinValidH || std::isinf(H)) return 0.0;
  return 0.90 * 0.56 * std::exp(-0.56 * H);
}

double Phi_s_slope(double H) {
  if (std::isnan(H)) return H;  // bad input stays visible
  if (H < kMinValidH || std::isinf(H)) return 0.0;
  if (H <= 5.0) return Phi_s(H) * (0.98 / H - 0.92 + 0.10 * H);
  return -0.25 * Phi_s(H);
}

double phi_c_slope(double h_m, double sigma_m) {
  check_sigma(sigma_m, "phi_c_slope");
  if (sigma_m == 0.0) return 0.0;
  const double H = h_m / sigma_m;
  return std::exp(-0.5 * H * H) * (0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2) / sigma_m;
}

FilmFactors film_factors(double h_m, double sigma_m, bool slopes) {
  check_sigma(sigma_m, "film_factors");
  FilmFactors f;
  if (sigma_m == 0.0) {  // the smooth limit H = +inf
    f.phi_x = phi_x(std::numeric_limits<double>::infinity());
    f.hT = gap_compliance_hT(h_m, 0.0);
    f.phi_c = phi_c(h_m, 0.0);
    return f;
  }
  const double H = h_m / sigma_m, Hh = held(H);
  const bool valid = !(H < kMinValidH) && !std::isinf(H);  // (NaN: the slopes below stay NaN)
  const double ex = std::exp(-0.56 * Hh);
  f.phi_x = 1.0 - 0.90 * ex;
  f.Phi_s = Hh <= 5.0 ? 1.899 * std::pow(Hh, 0.98) * std::exp(-0.92 * Hh + 0.05 * Hh * Hh) : 1.126 * std::exp(-0.25 * Hh);
  const double erfc_term = std::erfc(-H / std::numbers::sqrt2);
  const double g = std::exp(-0.5 * H * H);
  f.hT = 0.5 * h_m * erfc_term + sigma_m * (0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2) * g;
  f.phi_c = 0.5 * erfc_term;
  if (slopes) {
    if (std::isnan(H)) {
      f.phi_x_slope = f.Phi_s_slope = H;
    } else if (valid) {
      f.phi_x_slope = 0.90 * 0.56 * ex;
      f.Phi_s_slope = H <= 5.0 ? f.Phi_s * (0.98 / H - 0.92 + 0.10 * H) : -0.25 * f.Phi_s;
    }
    f.phi_c_slope = g * (0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2) / sigma_m;
  }
  return f;
}

double roughness_ratio(double sigma1_m, double sigma2_m) {
  check_sigma(sigma1_m, "roughness_ratio");
  check_sigma(sigma2_m, "roughness_ratio");
  const double s2 = sigma1_m * sigma1_m + sigma2_m * sigma2_m;
  if (s2 == 0.0) return 0.0;
  return (sigma1_m * sigma1_m - sigma2_m * sigma2_m) / s2;
}

}  // namespace egm::flow
