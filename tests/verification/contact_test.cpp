// Asperity contact laws (solver/src/contact.cpp, docs/model.md §8).
#include "egm/contact.hpp"
#include "egm/table_readers.hpp"
#include "egm/text_input.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>

#include "egm/input_error.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

// Independent reference for F_n(l) = (1/sqrt(2 pi)) int_l^inf (s - l)^n exp(-s^2/2) ds:
// composite Simpson in u with s = l + u^2 (integrand 2 u^(2n+1) phi(l + u^2),
// smooth), over u in [0, sqrt(40 - l)], 40000 panels (truncation and
// discretisation both < 1e-12 relative for -1 <= l <= 4).
double reference_F(double n, double l) {
  const double hi = std::sqrt(40.0 - l);
  const int N = 40000;
  const double du = hi / N;
  double s = 0;
  for (int k = 0; k <= N; ++k) {
    const double u = k * du, u2 = u * u;
    const double f = 2.0 * std::pow(u, 2.0 * n + 1.0) * std::exp(-0.5 * (l + u2) * (l + u2)) /
                     std::sqrt(2.0 * kPi);
    s += (k == 0 || k == N ? 1.0 : (k % 2 ? 4.0 : 2.0)) * f;
  }
  return s * du / 3.0;
}

// F_n(0) = 2^((n-1)/2) Gamma((n+1)/2) / sqrt(2 pi)  (moments of the half-normal).
double F_at_zero(double n) { return std::pow(2.0, 0.5 * (n - 1.0)) * std::tgamma(0.5 * (n + 1.0)) / std::sqrt(2.0 * kPi); }

egm::ContactParams gt_params() {
  egm::ContactParams p;
  p.model = "greenwood_tripp";
  p.sigma_m = 0.5e-6;
  p.eta_beta_sigma = 0.04;
  p.sigma_over_beta = 0.01;
  p.composite_modulus_pa = 1e11;
  return p;
}

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "egm_contact_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// The InputError message of reading a contact table file with this text.
std::string table_error(const std::string& name, const std::string& text, std::string* path_out = nullptr) {
  const std::string path = temp_file(name, text).string();
  if (path_out) *path_out = path;
  try {
    egm::parse_contact_table(egm::read_text_file(path, "contact table"), path);
  } catch (const egm::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// ----------------------------------------------------------------------------
// Greenwood-Tripp integrals.

TEST(GreenwoodTrippIntegrals, ValuesAtZero) {
  // docs/model.md §8: F_5/2(0) = 0.61663, F_2(0) = 0.5; exact half-normal moments.
  constexpr double kRelTol = 1e-13;  // of the exact Gamma-function values
  EXPECT_NEAR(egm::greenwood_tripp_F2(0.0), 0.5, kRelTol * 0.5);
  EXPECT_NEAR(egm::greenwood_tripp_F52(0.0), F_at_zero(2.5), kRelTol * F_at_zero(2.5));
  EXPECT_NEAR(egm::greenwood_tripp_F52(0.0), 0.61663, 5e-6);  // the 5 digits docs/model.md prints
}

TEST(GreenwoodTrippIntegrals, MatchDirectQuadratureOfTheDefiningIntegral) {
  // Reference: Simpson quadrature of the defining integral (reference_F above);
  // mpmath (30 digits) gives e.g. F_5/2(1) = 0.080562335570811469, F_2(-1) = 1.9246602166562292.
  // Measured agreement: <= 2e-13 relative; the brief asks for 1e-6.
  constexpr double kRelTol = 1e-6;  // of the reference value
  for (double l : {-1.0, 0.5, 1.0, 2.0, 3.0, 4.0}) {
    const double r2 = reference_F(2.0, l), r52 = reference_F(2.5, l);
    EXPECT_NEAR(egm::greenwood_tripp_F2(l), r2, kRelTol * r2) << "l = " << l;
    EXPECT_NEAR(egm::greenwood_tripp_F52(l), r52, kRelTol * r52) << "l = " << l;
  }
  // Two mpmath values to 16 digits, to catch a wrong reference as well.
  EXPECT_NEAR(egm::greenwood_tripp_F52(1.0), 0.080562335570811469, 1e-12 * 0.0806);
  EXPECT_NEAR(egm::greenwood_tripp_F2(-1.0), 1.9246602166562292, 1e-12 * 1.92);
}

TEST(GreenwoodTrippIntegrals, ContinuousAndSmoothAtZero) {
  // F_5/2: quadrature for l < 1e-3, closed form above; at l = 0 both meet.
  // Slope: dF_n/dl = -n F_(n-1), so F_5/2'(0) = -(5/2) F_3/2(0). Central
  // difference over +-2e-3 spans the two branches; its truncation error is
  // ~ (2e-3)^2 |F'''| / 6 ~ 1e-6 of the slope.
  const double d = 2e-3;
  const double slope = (egm::greenwood_tripp_F52(d) - egm::greenwood_tripp_F52(-d)) / (2 * d);
  EXPECT_NEAR(slope, -2.5 * F_at_zero(1.5), 1e-5 * 2.5 * F_at_zero(1.5));
  // No jump at the branch switch l = 1e-3: the step over 2e-9 is the slope times 2e-9.
  const double jump = egm::greenwood_tripp_F52(1e-3 + 1e-9) - egm::greenwood_tripp_F52(1e-3 - 1e-9);
  EXPECT_NEAR(jump, -2.5 * reference_F(1.5, 1e-3) * 2e-9, 1e-12);  // abs, F ~ 0.6 so 2e-12 relative
  // Across 0 itself: F(1e-12) - F(-1e-12) = F'(0) 2e-12, to 1e-14 (round-off of F ~ 0.6).
  EXPECT_NEAR(egm::greenwood_tripp_F52(1e-12) - egm::greenwood_tripp_F52(-1e-12), -2.5 * F_at_zero(1.5) * 2e-12, 1e-14);
  EXPECT_NEAR(egm::greenwood_tripp_F2(1e-12) - egm::greenwood_tripp_F2(-1e-12), -2.0 * F_at_zero(1.0) * 2e-12, 1e-14);
}

TEST(GreenwoodTrippIntegrals, PositiveMonotoneDecreasingAndZeroFarAway) {
  double prev2 = egm::greenwood_tripp_F2(-8.0), prev52 = egm::greenwood_tripp_F52(-8.0);
  for (double l = -8.0 + 0.01; l <= 12.0; l += 0.01) {
    const double f2 = egm::greenwood_tripp_F2(l), f52 = egm::greenwood_tripp_F52(l);
    ASSERT_GT(f2, 0.0) << l;
    ASSERT_GT(f52, 0.0) << l;
    ASSERT_LT(f2, prev2) << "F_2 not decreasing at l = " << l;
    ASSERT_LT(f52, prev52) << "F_5/2 not decreasing at l = " << l;
    prev2 = f2;
    prev52 = f52;
  }
  // Deep contact: F_n(l) -> E[(X - l)^n] ~ |l|^n (1 + n(n-1)/(2 l^2)) for l -> -inf.
  const double l = -100;
  EXPECT_NEAR(egm::greenwood_tripp_F52(l), std::pow(100.0, 2.5) * (1 + 2.5 * 1.5 / 2 / 1e4), 1e-6 * 1e5);
  EXPECT_NEAR(egm::greenwood_tripp_F2(l), 1e4 + 1.0, 1e-9 * 1e4);  // exactly l^2 + 1 up to e^-5000
  // Past the underflow of exp(-l^2/2): exactly 0.
  EXPECT_EQ(egm::greenwood_tripp_F52(40.0), 0.0);
  EXPECT_EQ(egm::greenwood_tripp_F2(40.0), 0.0);
  EXPECT_TRUE(std::isnan(egm::greenwood_tripp_F52(std::nan(""))));
}

// ----------------------------------------------------------------------------
// Greenwood-Tripp law.

TEST(GreenwoodTrippLaw, PressureAndAreaMatchHandCalculation) {
  // Hand calculation (mpmath, 30 digits) for eta beta sigma = 0.04,
  // sigma/beta = 0.01, E* = 1e11 Pa: K' = (16 sqrt2/15) pi 0.04^2 sqrt(0.01)
  // = 7.58252021445694e-4;
  //   H = 1: p = K' E* F_5/2(1) = 6108655.3798954 Pa, a = pi^2 0.04^2 F_2(1) = 1.18971817162688e-3;
  //   H = 0: p = 46756414.304694 Pa, a = 7.89568352087149e-3.
  constexpr double kRelTol = 1e-10;  // of the hand values
  const auto law = egm::make_contact_law(gt_params());
  EXPECT_EQ(law->name(), "greenwood_tripp");
  EXPECT_EQ(law->composite_modulus_pa(), 1e11);
  auto s = law->at(0.5e-6);
  EXPECT_NEAR(s.pressure_pa, 6108655.3798954, kRelTol * 6.1e6);
  EXPECT_NEAR(s.area_fraction, 1.18971817162688e-3, kRelTol * 1.19e-3);
  s = law->at(0.0);
  EXPECT_NEAR(s.pressure_pa, 46756414.304694, kRelTol * 4.7e7);
  EXPECT_NEAR(s.area_fraction, 7.89568352087149e-3, kRelTol * 7.9e-3);
  // Deep contact: pi^2 0.04^2 F_2(-30) = 0.0158 * 901 > 1 -> capped at 1.
  EXPECT_EQ(law->at(-15e-6).area_fraction, 1.0);
  // Far apart: no contact.
  EXPECT_EQ(law->at(25e-6).pressure_pa, 0.0);
}

// ----------------------------------------------------------------------------
// Elastic-plastic law (GT integral with the Zhao-Maietta-Chang asperity law).

egm::ContactParams ep_params(double hardness_pa) {
  auto p = gt_params();
  p.model = "elastic_plastic";
  p.hardness_pa = hardness_pa;
  return p;
}

TEST(ElasticPlasticLaw, ReducesToGreenwoodTrippForHugeHardness) {
  const auto gt = egm::make_contact_law(gt_params());
  const auto ep = egm::make_contact_law(ep_params(1e6 * 1e11));
  EXPECT_EQ(ep->name(), "elastic_plastic");
  constexpr double kRelTol = 1e-14;  // same closed forms
  for (double H : {-3.0, -1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 4.0}) {
    const auto a = ep->at(H * 0.5e-6), b = gt->at(H * 0.5e-6);
    EXPECT_NEAR(a.pressure_pa, b.pressure_pa, kRelTol * b.pressure_pa) << H;
    EXPECT_NEAR(a.area_fraction, b.area_fraction, kRelTol * b.area_fraction) << H;
  }
}

TEST(ElasticPlasticLaw, ElasticBranchOfTheQuadratureEqualsGreenwoodTripp) {
  // Hardness 1.2 E*: yield onset t1 = w1/sigma = (pi K Hn / 2)^2 R/sigma ~ 59
  // (K = 0.577, R/sigma = 0.5/0.01). At H = -25 the Gaussian weight reaches
  // t = 39 - H = 64 > t1, so the law takes its quadrature path, but the weight
  // beyond t1 is ~ Q(34) ~ 1e-253: the result must be GT's closed form.
  auto gp = gt_params();
  gp.eta_beta_sigma = 0.01;  // keeps p < hardness and a < 1 at H = -25
  auto pp = gp;
  pp.model = "elastic_plastic";
  pp.hardness_pa = 1.2e11;
  const auto gt = egm::make_contact_law(gp), ep = egm::make_contact_law(pp);
  constexpr double kRelTol = 1e-10;  // quadrature tolerance 1e-13 (conservative estimate)
  for (double H : {-25.0, -20.0}) {
    const auto a = ep->at(H * 0.5e-6), b = gt->at(H * 0.5e-6);
    ASSERT_LT(b.pressure_pa, pp.hardness_pa);
    ASSERT_LT(b.area_fraction, 1.0);
    EXPECT_NEAR(a.pressure_pa, b.pressure_pa, kRelTol * b.pressure_pa) << H;
    EXPECT_NEAR(a.area_fraction, b.area_fraction, kRelTol * b.area_fraction) << H;
  }
}

// Independent dimensional evaluation of the GT pair integral with the ZMC
// asperity law (not the normalised single integral the law uses):
//   p_c = eta^2 int pdf(z) G_P(z - h) dz,  G_P(delta) = 4 pi beta int_0^delta P(x) dx,
// (offset integral int P(delta - r^2/(4 beta)) 2 pi r dr), pair radius R = beta/2;
// ZMC: elastic P = (4/3) E* R^1/2 w^3/2 up to w1 = (pi K H/(2E*))^2 R,
// A = pi R w (1 - 2x^3 + 3x^2), p_m = H - H(1 - (2/3)K) ln(w2/w)/ln(54) up to
// w2 = 54 w1, then P = 2 pi R w H. Cumulative trapezoid on t = w/sigma with
// step 1e-4 (relative error ~ 1e-7 at the kinks).
struct BruteForce {
  double p_pa, area;
};
BruteForce brute_force_ep(const egm::ContactParams& c, double h_m) {
  const double sigma = c.sigma_m, beta = sigma / c.sigma_over_beta;
  const double eta = c.eta_beta_sigma / (beta * sigma), R = beta / 2, E = c.composite_modulus_pa;
  const double Hd = c.hardness_pa, K = 0.454 + 0.41 * c.poisson_ratio;
  const double w1 = std::pow(kPi * K * Hd / (2 * E), 2) * R, w2 = 54 * w1;
  const auto area = [&](double w) {
    if (w <= w1) return kPi * R * w;
    if (w >= w2) return 2 * kPi * R * w;
    const double x = (w - w1) / (w2 - w1);
    return kPi * R * w * (1 - 2 * x * x * x + 3 * x * x);
  };
  const auto load = [&](double w) {
    if (w <= w1) return 4.0 / 3.0 * E * std::sqrt(R) * std::pow(w, 1.5);
    if (w >= w2) return Hd * area(w);
    return (Hd - Hd * (1 - 2.0 / 3.0 * K) * std::log(w2 / w) / std::log(54.0)) * area(w);
  };
  const double H = h_m / sigma, dt = 1e-4;
  const int n = static_cast<int>((39.0 - H) / dt);
  double GP = 0, GA = 0, p = 0, a = 0, prevP = 0, prevA = 0;
  for (int k = 1; k <= n; ++k) {
    const double w = k * dt * sigma;
    const double P = load(w), A = area(w);
    GP += 0.5 * (P + prevP) * dt * sigma;
    GA += 0.5 * (A + prevA) * dt * sigma;
    prevP = P;
    prevA = A;
    const double wgt = std::exp(-0.5 * std::pow(H + k * dt, 2)) / std::sqrt(2 * kPi) * dt;  // pdf(z) dz
    p += wgt * 4 * kPi * beta * GP;
    a += wgt * 4 * kPi * beta * GA;
  }
  return {eta * eta * p, eta * eta * a};
}

TEST(ElasticPlasticLaw, MatchesDimensionalPairIntegral) {
  constexpr double kRelTol = 1e-7;  // of the brute-force value (its own error <= 1e-8, measured)
  // Hertz everywhere (huge hardness): the dimensional pair integral must give
  // docs/model.md's K' E* F_5/2 and pi^2 (eta beta sigma)^2 F_2, which checks the
  // pair geometry (R = beta/2, offset r^2/(4 beta)) the law builds on.
  {
    const auto c = ep_params(1e20);
    const auto gt = egm::make_contact_law(gt_params());
    for (double H : {0.0, 1.5}) {
      const auto b = brute_force_ep(c, H * c.sigma_m);
      const auto s = gt->at(H * c.sigma_m);
      EXPECT_NEAR(s.pressure_pa, b.p_pa, kRelTol * b.p_pa) << H;
      EXPECT_NEAR(s.area_fraction, b.area, kRelTol * b.area) << H;
    }
  }
  // Real elastic-plastic cases, E* = 1e11 Pa: hardness 2e10 (t1 = w1/sigma = 1.6,
  // t2 = 89), 3e9 (t1 = 0.037, t2 = 2.0) and 3e8 (t1 = 3.7e-4, nearly all
  // asperities fully plastic); eta beta sigma = 0.01 keeps both caps inactive.
  for (double hard : {2e10, 3e9, 3e8}) {
    auto c = ep_params(hard);
    c.eta_beta_sigma = 0.01;
    const auto ep = egm::make_contact_law(c);
    for (double H : {-1.0, 0.0, 1.0, 2.5}) {
      const auto b = brute_force_ep(c, H * c.sigma_m);
      const auto s = ep->at(H * c.sigma_m);
      ASSERT_LT(s.pressure_pa, hard);
      ASSERT_LT(s.area_fraction, 1.0);
      EXPECT_NEAR(s.pressure_pa, b.p_pa, kRelTol * b.p_pa) << "hardness " << hard << " H " << H;
      EXPECT_NEAR(s.area_fraction, b.area, kRelTol * b.area) << "hardness " << hard << " H " << H;
    }
  }
}

TEST(ElasticPlasticLaw, CappedByHardnessAndNominalArea) {
  for (double hard : {3e8, 1e9, 5e9, 5e10}) {
    const auto ep = egm::make_contact_law(ep_params(hard));
    double prev_p = INFINITY, prev_a = INFINITY;
    for (double H = -30.0; H <= 6.0; H += 0.05) {
      const auto s = ep->at(H * 0.5e-6);
      ASSERT_LE(s.pressure_pa, hard) << hard << " " << H;
      ASSERT_GE(s.pressure_pa, 0.0);
      ASSERT_LE(s.area_fraction, 1.0);
      ASSERT_GE(s.area_fraction, 0.0);
      // Non-increasing with the gap (up to the quadrature tolerance).
      ASSERT_LE(s.pressure_pa, prev_p * (1 + 1e-12)) << hard << " " << H;
      ASSERT_LE(s.area_fraction, prev_a * (1 + 1e-12)) << hard << " " << H;
      prev_p = s.pressure_pa;
      prev_a = s.area_fraction;
    }
    // Deep contact: both caps reached.
    const auto deep = ep->at(-30 * 0.5e-6);
    EXPECT_EQ(deep.pressure_pa, hard);
    EXPECT_EQ(deep.area_fraction, 1.0);
  }
}

TEST(ElasticPlasticLaw, FullyPlasticLimitCarriesHardnessOverTheRealArea) {
  // Soft surface (H/E* = 1e-3, t2 = 54 t1 = 2e-3): nearly every contact is
  // fully plastic (ZMC: mean pressure = hardness), so p_c = hardness * a_r.
  constexpr double kRelTol = 2e-2;  // the elastic and transitional asperities near t = 0
  const double hard = 1e8;
  const auto ep = egm::make_contact_law(ep_params(hard));
  for (double H : {-1.0, 0.0, 1.0, 2.0}) {
    const auto s = ep->at(H * 0.5e-6);
    EXPECT_NEAR(s.pressure_pa, hard * s.area_fraction, kRelTol * s.pressure_pa) << H;
    EXPECT_LT(s.pressure_pa, hard * s.area_fraction) << H;  // p_m <= hardness
  }
}

// ----------------------------------------------------------------------------
// Table law.

// A table law's parameters, its rows read from the file (egm/table_readers.hpp).
egm::ContactParams table_params(const std::string& path) {
  auto p = gt_params();
  p.model = "table";
  p.table_path = path;
  p.table = egm::parse_contact_table(egm::read_text_file(path, "contact table"), path);
  return p;
}

TEST(TableLaw, InterpolatesLinearlyAndClampsAtTheEnds) {
  // tests/data/contact_table_linear.csv: (0, 1e-3, 0.1) -> (4, 0, 0).
  const std::string path = std::string(EGM_SOURCE_DIR) + "/tests/data/contact_table_linear.csv";
  const auto law = egm::make_contact_law(table_params(path));
  EXPECT_NE(law->name().find("contact_table_linear.csv"), std::string::npos);
  const double E = 1e11, s = 0.5e-6;
  constexpr double kRelTol = 1e-14;  // linear interpolation is exact here
  auto c = law->at(1.0 * s);
  EXPECT_NEAR(c.pressure_pa, E * 0.75e-3, kRelTol * E * 1e-3);
  EXPECT_NEAR(c.area_fraction, 0.075, kRelTol);
  c = law->at(-2.0 * s);  // below the first row: hold it
  EXPECT_DOUBLE_EQ(c.pressure_pa, E * 1e-3);
  EXPECT_DOUBLE_EQ(c.area_fraction, 0.1);
  c = law->at(9.0 * s);  // above the last row: hold it (0)
  EXPECT_EQ(c.pressure_pa, 0.0);
  EXPECT_EQ(c.area_fraction, 0.0);
}

TEST(TableLaw, RoundTripOfGreenwoodTripp) {
  // Tabulate GT at h/sigma = -2 ... 6 (step 0.02, 17 digits), read it back:
  // exact at the nodes (to printing round-off), and between nodes within the
  // linear-interpolation error |f''| dh^2 / 8 of GT.
  const auto gt = egm::make_contact_law(gt_params());
  const double E = 1e11, s = 0.5e-6;
  std::ostringstream os;
  os.precision(17);
  os << "# GT table, eta beta sigma 0.04, sigma/beta 0.01\nh_over_sigma, p_over_Estar, area_fraction\n";
  for (int k = 0; k <= 400; ++k) {
    const double H = -2.0 + 0.02 * k;
    const auto c = gt->at(H * s);
    os << H << "," << c.pressure_pa / E << "," << c.area_fraction << "\n";
  }
  const auto law = egm::make_contact_law(table_params(temp_file("gt_table.csv", os.str()).string()));
  for (int k = 0; k < 400; k += 7) {
    const double H = -2.0 + 0.02 * k;
    const auto a = law->at(H * s), b = gt->at(H * s);
    EXPECT_NEAR(a.pressure_pa, b.pressure_pa, 1e-14 * b.pressure_pa + 1e-300) << H;
    EXPECT_NEAR(a.area_fraction, b.area_fraction, 1e-14 * b.area_fraction + 1e-300) << H;
    // Midway: linear interpolation error (dh^2/8) |F''|; for these Gaussian-tail
    // integrals F''/F = n(n-1) F_(n-2)/F_n <= (max(H,0) + 1)^2 + 1 on this range
    // (~ (H + n/H)^2 for large H, 2.5 at H = 0); a factor 2 of margin.
    const double Hm = H + 0.01;
    const double tol = 2 * (0.02 * 0.02 / 8) * (std::pow(std::max(Hm, 0.0) + 1, 2) + 1);
    const auto m = law->at(Hm * s), g = gt->at(Hm * s);
    EXPECT_NEAR(m.pressure_pa, g.pressure_pa, tol * g.pressure_pa) << Hm;
    EXPECT_NEAR(m.area_fraction, g.area_fraction, tol * g.area_fraction) << Hm;
  }
}

TEST(TableLaw, BadFilesNameTheFileAndTheLine) {
  std::string path;
  std::string msg = table_error("missing_column.csv", "h_over_sigma,p_over_Estar\n0,1e-3\n4,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":1: expected", 0), 0u) << msg;
  EXPECT_NE(msg.find("area_fraction"), std::string::npos) << msg;

  msg = table_error("not_increasing.csv",
                    "# comment\nh_over_sigma,p_over_Estar,area_fraction\n0,1e-3,0.1\n1,5e-4,0.05\n1,0,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":5: expected", 0), 0u) << msg;
  EXPECT_NE(msg.find("increase"), std::string::npos) << msg;

  msg = table_error("not_a_number.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e-3,0.1\n2,abc,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":3: expected", 0), 0u) << msg;
  EXPECT_NE(msg.find("'abc'"), std::string::npos) << msg;

  msg = table_error("trailing_junk.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e-3x,0.1\n2,0,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":2: expected", 0), 0u) << msg;

  msg = table_error("wrong_count.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e-3,0.1\n2,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":3: expected 3", 0), 0u) << msg;

  msg = table_error("area_above_one.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e-3,1.5\n2,0,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":2: expected area_fraction in [0, 1]", 0), 0u) << msg;

  // Found by fuzz/contact_table_fuzz: E* x 1e308 was an infinite contact pressure.
  msg = table_error("huge_pressure.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e308,0.1\n2,0,0\n", &path);
  EXPECT_EQ(msg.rfind(path + ":2: expected p_over_Estar in [0, 1]", 0), 0u) << msg;

  msg = table_error("one_row.csv", "h_over_sigma,p_over_Estar,area_fraction\n0,1e-3,0.1\n", &path);
  EXPECT_EQ(msg.rfind(path + ":2: expected at least 2 data rows", 0), 0u) << msg;

  EXPECT_THROW(
      {
        try {
          table_params("/nonexistent/dir/table.csv");
        } catch (const egm::InputError& e) {
          EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/table.csv"), std::string::npos);
          throw;
        }
      },
      egm::InputError);
}

// ----------------------------------------------------------------------------
// Parameter validation.

std::string params_error(const egm::ContactParams& p) {
  try {
    egm::make_contact_law(p);
  } catch (const egm::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MakeContactLaw, RejectsBadParameters) {
  auto p = gt_params();
  p.model = "lee_ren";
  std::string msg = params_error(p);
  EXPECT_NE(msg.find("'lee_ren'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Valid contact models are: greenwood_tripp elastic_plastic table"), std::string::npos) << msg;

  p = gt_params();
  p.sigma_m = 0;
  EXPECT_NE(params_error(p).find("sigma_m"), std::string::npos);
  p = gt_params();
  p.composite_modulus_pa = -1;
  EXPECT_NE(params_error(p).find("composite_modulus_pa"), std::string::npos);
  p = gt_params();
  p.eta_beta_sigma = 0;
  EXPECT_NE(params_error(p).find("eta_beta_sigma"), std::string::npos);
  p = gt_params();
  p.sigma_over_beta = NAN;
  EXPECT_NE(params_error(p).find("sigma_over_beta"), std::string::npos);
  p = ep_params(0);
  EXPECT_NE(params_error(p).find("hardness_pa"), std::string::npos);
  p = ep_params(1e9);
  p.poisson_ratio = 0.5;
  EXPECT_NE(params_error(p).find("poisson_ratio"), std::string::npos);
  p = gt_params();
  p.model = "table";  // and no rows
  EXPECT_NE(params_error(p).find("at least 2 rows"), std::string::npos);
  // Hardness is not needed by Greenwood-Tripp.
  EXPECT_NO_THROW(egm::make_contact_law(gt_params()));
}

// ----------------------------------------------------------------------------
// contact_field.

TEST(ContactField, ForceCentroidFrictionAndHeatOnACartesianGrid) {
  // Linear table law p = E* 1e-3 (4 - H)/4 and linear gap H = 0.5 + 50 x (x in m)
  // on [0, 0.04] x [0, 0.03], 8 x 3 cells: p is linear in x, so the midpoint
  // sums have closed forms: sum p dA = Ly int p dx exactly, and
  // sum x p dA = Ly (int x p dx - dx^2 p' Lx / 12) (midpoint error of the
  // quadratic x p). y centroid: Ly / 2 by symmetry.
  const std::string path = std::string(EGM_SOURCE_DIR) + "/tests/data/contact_table_linear.csv";
  const auto law = egm::make_contact_law(table_params(path));
  const double E = 1e11, sigma = 0.5e-6, Lx = 0.04, Ly = 0.03, mu = 0.1;
  const int nx = 8, ny = 3;
  const auto g = egm::StructuredGrid::cartesian(0, Lx, nx, 0, Ly, ny);
  const int n = g.cells();
  std::vector<char> inc(n, 1);
  std::vector<double> area(n), h(n), ux(n, 3.0), uy(n, -4.0);
  for (int c = 0; c < n; ++c) {
    area[c] = g.area(c % nx);
    h[c] = sigma * (0.5 + 50.0 * g.xi_c(c % nx));
  }
  const auto f = egm::contact_field(g, inc, area, h, ux, uy, *law, mu);
  // p(x) = a0 + a1 x.
  const double a0 = E * 1e-3 * (4 - 0.5) / 4, a1 = -E * 1e-3 * 50.0 / 4;
  const double int_p = a0 * Lx + a1 * Lx * Lx / 2;
  const double int_xp = a0 * Lx * Lx / 2 + a1 * Lx * Lx * Lx / 3;
  const double dx = Lx / nx;
  const double F = Ly * int_p, Mx = Ly * (int_xp - dx * dx * a1 * Lx / 12);
  constexpr double kRelTol = 1e-12;  // round-off of the sums
  EXPECT_NEAR(f.force_n, F, kRelTol * F);
  EXPECT_NEAR(f.x_m, Mx / F, kRelTol * Lx);
  EXPECT_NEAR(f.y_m, Ly / 2, kRelTol * Ly);
  // Friction opposes U = (3, -4) m/s, |U| = 5: tau = -mu p (0.6, -0.8); heat = mu p |U|.
  for (int c = 0; c < n; ++c) {
    const double p = law->at(h[c]).pressure_pa;
    EXPECT_DOUBLE_EQ(f.pressure_pa[c], p);
    EXPECT_DOUBLE_EQ(f.area_fraction[c], law->at(h[c]).area_fraction);
    EXPECT_NEAR(f.tau_xi_pa[c], -mu * p * 0.6, 1e-14 * p);
    EXPECT_NEAR(f.tau_eta_pa[c], mu * p * 0.8, 1e-14 * p);
    EXPECT_NEAR(f.heat_w_per_m2[c], mu * p * 5.0, 1e-14 * p);
  }
  EXPECT_NEAR(f.friction_power_w, mu * 5.0 * F, kRelTol * mu * 5.0 * F);
  EXPECT_DOUBLE_EQ(f.contact_area_fraction, 1.0);

  // Exclude cell 0, stop cell 1 (U = 0), open cell 2 beyond the table (p = 0).
  inc[0] = 0;
  ux[1] = uy[1] = 0;
  h[2] = 10 * sigma;
  const auto f2 = egm::contact_field(g, inc, area, h, ux, uy, *law, mu);
  EXPECT_EQ(f2.pressure_pa[0], 0.0);
  EXPECT_EQ(f2.heat_w_per_m2[0], 0.0);
  EXPECT_GT(f2.pressure_pa[1], 0.0);
  EXPECT_EQ(f2.tau_xi_pa[1], 0.0);
  EXPECT_EQ(f2.tau_eta_pa[1], 0.0);
  EXPECT_EQ(f2.heat_w_per_m2[1], 0.0);
  EXPECT_EQ(f2.pressure_pa[2], 0.0);
  const double dF = (f.pressure_pa[0] + f.pressure_pa[2]) * area[0];
  EXPECT_NEAR(f2.force_n, F - dF, kRelTol * F);
  EXPECT_NEAR(f2.friction_power_w, f.friction_power_w - mu * 5.0 * (f.pressure_pa[0] + f.pressure_pa[1] + f.pressure_pa[2]) * area[0],
              kRelTol * f.friction_power_w);
  // Contact area: 22 of the 23 included cells (all of equal area) carry p > 1e-9 E*.
  EXPECT_NEAR(f2.contact_area_fraction, 22.0 / 23.0, 1e-15);

  // Sizes must match the grid.
  EXPECT_THROW(egm::contact_field(g, inc, area, std::vector<double>(n - 1, 0.0), ux, uy, *law, mu),
               std::invalid_argument);
}

TEST(ContactField, PolarCentroidOfAUniformAnnularSector) {
  // Uniform p on r in [0.01, 0.02], theta in [-pi/4, pi/4]: centroid at
  // y = 0, x = (2/3) (r1^3 - r0^3)/(r1^2 - r0^2) sin(a)/a, a = pi/4 (exact,
  // continuous); the cell-centre sums converge to it at second order.
  const auto law = egm::make_contact_law(gt_params());
  const double r0 = 0.01, r1 = 0.02, a = kPi / 4;
  const auto g = egm::StructuredGrid::polar(r0, r1, 40, -a, a, 60, false);
  const int n = g.cells();
  std::vector<char> inc(n, 1);
  std::vector<double> area(n), h(n, 0.5e-6), ur(n, 0.0), ut(n, 2.0);
  for (int c = 0; c < n; ++c) area[c] = g.area(c % g.n_xi());
  const auto f = egm::contact_field(g, inc, area, h, ur, ut, *law, 0.1);
  const double p = law->at(0.5e-6).pressure_pa;
  const double A = 0.5 * (r1 * r1 - r0 * r0) * 2 * a;
  EXPECT_NEAR(f.force_n, p * A, 1e-12 * p * A);  // exact annular-sector cell areas
  const double xc = 2.0 / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0) / (r1 * r1 - r0 * r0) * std::sin(a) / a;
  EXPECT_NEAR(f.x_m, xc, 1e-4 * xc);  // second-order discretisation error (dtheta^2/24 ~ 3e-5)
  EXPECT_NEAR(f.y_m, 0.0, 1e-12 * xc);
  EXPECT_NEAR(f.tau_eta_pa[0], -0.1 * p, 1e-14 * p);  // opposes +theta sliding
  EXPECT_EQ(f.tau_xi_pa[0], 0.0);
}

}  // namespace
