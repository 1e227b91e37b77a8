// Patir-Cheng flow / shear factors and gap compliance (docs/model.md §4).
#include "egm/flow_factors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace {

namespace flow = egm::flow;
constexpr double kInf = std::numeric_limits<double>::infinity();

// docs/model.md §4 check-value table (4 decimals).
struct CheckRow {
  double H, phi_x, Phi_s, phi_f, phi_fp, Phi_fs;
};
constexpr CheckRow kTable[] = {
    {1.0, 0.4859, 0.7956, 1.6366, 0.2764, 1.1468},
    {2.0, 0.7063, 0.7266, 1.7460, 0.6260, 0.7321},
    {3.0, 0.8323, 0.5532, 1.1667, 0.8067, 0.2996},
    {5.0, 0.9453, 0.3226, 1.0446, 0.9484, 0.0485},
};
constexpr double kTableAbsTol = 1e-3;  // absolute, on factors of order 1

TEST(FlowFactors, CheckTableExceptPhiF) {
  for (const auto& r : kTable) {
    EXPECT_NEAR(flow::phi_x(r.H), r.phi_x, kTableAbsTol) << "H=" << r.H;
    EXPECT_NEAR(flow::Phi_s(r.H), r.Phi_s, kTableAbsTol) << "H=" << r.H;
    EXPECT_NEAR(flow::phi_fp(r.H), r.phi_fp, kTableAbsTol) << "H=" << r.H;
    EXPECT_NEAR(flow::Phi_fs(r.H), r.Phi_fs, kTableAbsTol) << "H=" << r.H;
  }
}

// The table's phi_f at H = 1, 2 was computed with eps* = 1/300; with the
// eps* = 0.0033 we use, the formula of docs/model.md §4 gives 1.6392 and 1.7472
// (hand evaluation of that formula). At H = 3 the ln term is multiplied by
// (1 - z^2)^3 = 0 and H = 5 is on the other branch, so eps* does not matter.
TEST(FlowFactors, CheckTablePhiF) {
  for (const auto& r : kTable) {
    EXPECT_NEAR(flow::phi_f(r.H, 1.0 / 300.0), r.phi_f, kTableAbsTol) << "H=" << r.H;
  }
  EXPECT_NEAR(flow::phi_f(1.0), 1.6392, kTableAbsTol);
  EXPECT_NEAR(flow::phi_f(2.0), 1.7472, kTableAbsTol);
  EXPECT_NEAR(flow::phi_f(3.0), 1.1667, kTableAbsTol);
  EXPECT_NEAR(flow::phi_f(5.0), 1.0446, kTableAbsTol);
  EXPECT_EQ(flow::phi_f(1.7), flow::phi_f(1.7, flow::kPhiFEpsStar));
  EXPECT_THROW(flow::phi_f(1.0, 0.0), std::invalid_argument);
}

// Both branches give 7/6 at H = 3 with slope -7/36 (exact evaluation at z = 1).
TEST(FlowFactors, PhiFJoinsSmoothlyAtH3) {
  constexpr double kAbsTol = 1e-9;  // absolute, on phi_f ~ 1.17
  EXPECT_NEAR(flow::phi_f(3.0), 7.0 / 6.0, 1e-14);
  constexpr double d = 1e-10;  // phi_f changes by 2 d 7/36 = 4e-11 across the join
  EXPECT_NEAR(flow::phi_f(3.0 + d), flow::phi_f(3.0 - d), kAbsTol);
  const double slope_below = (flow::phi_f(3.0) - flow::phi_f(3.0 - 1e-5)) / 1e-5;
  const double slope_above = (flow::phi_f(3.0 + 1e-5) - flow::phi_f(3.0)) / 1e-5;
  constexpr double kSlopeAbsTol = 1e-4;  // absolute, first-order one-sided differences
  EXPECT_NEAR(slope_below, -7.0 / 36.0, kSlopeAbsTol);
  EXPECT_NEAR(slope_above, -7.0 / 36.0, kSlopeAbsTol);
}

// phi_f for H > 3 switches to its large-z series at H = 15; the two agree.
TEST(FlowFactors, PhiFSeriesJoinsClosedForm) {
  constexpr double kAbsTol = 1e-11;  // absolute, on phi_f ~ 1.005
  EXPECT_NEAR(flow::phi_f(15.0 - 1e-9), flow::phi_f(15.0 + 1e-9), kAbsTol);
  // Series: phi_f = 1 + w^2/9 + w^4/33 + ..., w = 3/H.
  const double w = 3.0 / 1000.0;
  EXPECT_NEAR(flow::phi_f(1000.0), 1.0 + w * w / 9.0 + std::pow(w, 4) / 33.0, 1e-15);
}

// H -> infinity: the smooth (full-film, seed Eq. 2.11) limits.
TEST(FlowFactors, SmoothLimits) {
  EXPECT_EQ(flow::phi_x(kInf), 1.0);
  EXPECT_EQ(flow::Phi_s(kInf), 0.0);
  EXPECT_EQ(flow::phi_f(kInf), 1.0);
  EXPECT_EQ(flow::phi_fp(kInf), 1.0);
  EXPECT_EQ(flow::Phi_fs(kInf), 0.0);
  constexpr double kAbsTol = 1e-6;  // absolute, distance from the smooth limit
  for (double H : {100.0, 1e3, 1e6, 1e12}) {
    EXPECT_NEAR(flow::phi_x(H), 1.0, kAbsTol) << "H=" << H;
    EXPECT_NEAR(flow::Phi_s(H), 0.0, kAbsTol) << "H=" << H;
    EXPECT_NEAR(flow::phi_f(H), 1.0, 2e-4) << "H=" << H;  // 1 + (3/H)^2/9 = 1 + 1.0e-4 at H = 100
    EXPECT_GE(flow::phi_f(H), 1.0) << "H=" << H;
    EXPECT_NEAR(flow::phi_fp(H), 1.0, kAbsTol) << "H=" << H;
    EXPECT_EQ(flow::Phi_fs(H), 0.0) << "H=" << H;
  }
  // No cancellation blow-up: 1 + (3/H)^2/9 = 1 + 1e-12 at H = 1e6.
  EXPECT_NEAR(flow::phi_f(1e6), 1.0 + 1e-12, 1e-15);
}

// Below H = 0.5 every factor is held at its H = 0.5 value (header contract).
TEST(FlowFactors, HeldBelowHalf) {
  const double h0 = flow::kMinValidH;
  for (double H : {0.49, 0.3, 0.0, -2.0}) {
    EXPECT_EQ(flow::phi_x(H), flow::phi_x(h0)) << "H=" << H;
    EXPECT_EQ(flow::Phi_s(H), flow::Phi_s(h0)) << "H=" << H;
    EXPECT_EQ(flow::phi_f(H), flow::phi_f(h0)) << "H=" << H;
    EXPECT_EQ(flow::phi_fp(H), flow::phi_fp(h0)) << "H=" << H;
    EXPECT_EQ(flow::Phi_fs(H), flow::Phi_fs(h0)) << "H=" << H;
  }
  // And the hold does not leak above 0.5.
  EXPECT_GT(flow::phi_x(0.6), flow::phi_x(h0));
  // Values at the hold, from the formulas (hand evaluation):
  constexpr double kAbsTol = 1e-4;
  EXPECT_NEAR(flow::phi_x(h0), 0.3198, kAbsTol);
  EXPECT_NEAR(flow::Phi_s(h0), 0.6154, kAbsTol);
  EXPECT_NEAR(flow::phi_f(h0), 0.9087, kAbsTol);
  // The fit gives -0.0065 at H = 0.5; we clip it at 0 (a negative Poiseuille
  // shear factor has no meaning).
  EXPECT_NEAR(flow::phi_fp(h0), 0.0, kAbsTol);
  EXPECT_NEAR(flow::Phi_fs(h0), 0.7000, kAbsTol);
  EXPECT_TRUE(std::isnan(flow::phi_x(NAN)));
}

// ---------------------------------------------------------------- gap compliance

constexpr double kSigma = 0.4e-6;  // m, a typical composite roughness

TEST(GapCompliance, AtZeroGap) {
  constexpr double kRelTol = 1e-14;  // of sigma / sqrt(2 pi)
  const double expected = kSigma / std::sqrt(2.0 * std::numbers::pi);
  EXPECT_NEAR(flow::gap_compliance_hT(0.0, kSigma), expected, kRelTol * expected);
  EXPECT_DOUBLE_EQ(flow::phi_c(0.0, kSigma), 0.5);
}

TEST(GapCompliance, TendsToNominalGap) {
  constexpr double kRelTol = 1e-12;  // of h
  for (double H : {8.0, 10.0, 40.0}) {
    const double h = H * kSigma;
    EXPECT_NEAR(flow::gap_compliance_hT(h, kSigma), h, kRelTol * h) << "H=" << H;
    EXPECT_NEAR(flow::phi_c(h, kSigma), 1.0, 1e-12) << "H=" << H;
  }
  // Deep in contact the expected gap vanishes but stays positive.
  const double hT = flow::gap_compliance_hT(-10.0 * kSigma, kSigma);
  EXPECT_GT(hT, 0.0);
  EXPECT_LT(hT, 1e-20 * kSigma);
}

// E[max(h + X, 0)] >= max(h, 0) (Jensen) and >= h.
TEST(GapCompliance, BoundedBelowByNominalGap) {
  for (double H = -4.0; H <= 6.0; H += 0.25) {
    const double h = H * kSigma;
    EXPECT_GE(flow::gap_compliance_hT(h, kSigma), std::fmax(h, 0.0)) << "H=" << H;
  }
}

// phi_c is exactly d h_T / d h: central differences agree to 1e-6 relative.
TEST(GapCompliance, PhiCIsDerivativeOfHT) {
  constexpr double kRelTol = 1e-6;  // of phi_c
  const double dh = 1e-4 * kSigma;  // central-difference step (error ~ 1e-9)
  for (double H = -3.0; H <= 8.0; H += 0.125) {
    const double h = H * kSigma;
    const double fd =
        (flow::gap_compliance_hT(h + dh, kSigma) - flow::gap_compliance_hT(h - dh, kSigma)) / (2 * dh);
    const double pc = flow::phi_c(h, kSigma);
    EXPECT_NEAR(pc, fd, kRelTol * pc) << "H=" << H;
  }
}

// Seed B.5-B.6 (Wu & Zheng 1989 fit): phi_c = exp(-0.6912 + 0.782 H
// - 0.304 H^2 + 0.0401 H^3) for H < 3; docs/model.md §4 says the erf form
// matches it within ~0.5 %.
TEST(GapCompliance, MatchesWuZhengFit) {
  constexpr double kRelTol = 5e-3;  // of the Wu-Zheng value
  for (double H = 0.5; H < 3.0; H += 0.1) {
    const double wz = std::exp(-0.6912 + 0.782 * H - 0.304 * H * H + 0.0401 * H * H * H);
    EXPECT_NEAR(flow::phi_c(H * kSigma, kSigma), wz, kRelTol * wz) << "H=" << H;
  }
}

TEST(GapCompliance, SmoothSurfaces) {
  EXPECT_EQ(flow::gap_compliance_hT(2e-6, 0.0), 2e-6);
  EXPECT_EQ(flow::gap_compliance_hT(-1e-6, 0.0), 0.0);
  EXPECT_EQ(flow::phi_c(2e-6, 0.0), 1.0);
  EXPECT_EQ(flow::phi_c(-1e-6, 0.0), 0.0);
  EXPECT_THROW(flow::gap_compliance_hT(1e-6, -1e-7), std::invalid_argument);
  EXPECT_THROW(flow::phi_c(1e-6, NAN), std::invalid_argument);
}

// (sigma1^2 - sigma2^2) / sigma^2, sigma1 the moving gear surface.
TEST(RoughnessRatio, Values) {
  EXPECT_DOUBLE_EQ(flow::roughness_ratio(1e-6, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(flow::roughness_ratio(0.0, 1e-6), -1.0);
  EXPECT_DOUBLE_EQ(flow::roughness_ratio(0.3e-6, 0.3e-6), 0.0);
  EXPECT_DOUBLE_EQ(flow::roughness_ratio(3e-7, 4e-7), -7.0 / 25.0);
  EXPECT_EQ(flow::roughness_ratio(0.0, 0.0), 0.0);
  EXPECT_THROW(flow::roughness_ratio(-1e-7, 1e-7), std::invalid_argument);
}

// film_factors (the film's per-cell evaluation, sharing the exponentials and
// erfc) gives what the single functions give, on both sides of the hold at
// H = 0.5 and of the branch points H = 5, at h = 0 and h < 0, and smooth.
TEST(FlowFactors, FilmFactorsMatchTheSingleFunctions) {
  const double sigma = 0.4e-6;
  // the same formulas; only the compiler's contraction of products into fused
  // multiply-adds may differ between the two (a few units in the last place)
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-14 * std::max(std::abs(a), std::abs(b)); };
  for (double Hs : {-1.0, 0.0, 0.2, 0.5, 0.7, 1.0, 2.5, 4.999, 5.0, 5.001, 7.5, 20.0}) {
    const double h = Hs * sigma, H = h / sigma;  // (H as film_factors forms it)
    for (bool slopes : {false, true}) {
      const flow::FilmFactors f = flow::film_factors(h, sigma, slopes);
      EXPECT_TRUE(same(f.phi_x, flow::phi_x(H))) << "phi_x at H = " << H;
      EXPECT_TRUE(same(f.Phi_s, flow::Phi_s(H))) << "Phi_s at H = " << H;
      EXPECT_TRUE(same(f.hT, flow::gap_compliance_hT(h, sigma))) << "hT at H = " << H;
      EXPECT_TRUE(same(f.phi_c, flow::phi_c(h, sigma))) << "phi_c at H = " << H;
      EXPECT_TRUE(same(f.phi_x_slope, slopes ? flow::phi_x_slope(H) : 0.0)) << "phi_x_slope at H = " << H;
      EXPECT_TRUE(same(f.Phi_s_slope, slopes ? flow::Phi_s_slope(H) : 0.0)) << "Phi_s_slope at H = " << H;
      EXPECT_TRUE(same(f.phi_c_slope, slopes ? flow::phi_c_slope(h, sigma) : 0.0)) << "phi_c_slope at H = " << H;
    }
  }
  const flow::FilmFactors smooth = flow::film_factors(2e-6, 0.0, true);
  EXPECT_DOUBLE_EQ(smooth.phi_x, flow::phi_x(kInf));
  EXPECT_EQ(smooth.phi_x_slope, flow::phi_x_slope(kInf));
  EXPECT_EQ(smooth.Phi_s_slope, 0.0);
  const flow::FilmFactors nan = flow::film_factors(std::numeric_limits<double>::quiet_NaN(), sigma, true);
  EXPECT_TRUE(std::isnan(nan.phi_x) && std::isnan(nan.hT) && std::isnan(nan.phi_x_slope) && std::isnan(nan.Phi_s_slope));
  EXPECT_DOUBLE_EQ(smooth.hT, 2e-6);
  EXPECT_DOUBLE_EQ(smooth.phi_c, 1.0);
  EXPECT_EQ(smooth.Phi_s, 0.0);
  EXPECT_EQ(smooth.phi_c_slope, 0.0);
  EXPECT_THROW(flow::film_factors(1e-6, -1e-7, true), std::invalid_argument);
}

}  // namespace

// The analytic slopes the film uses for its gap sensitivities against central
// differences of the values (step 1e-5 in H, truncation error ~1e-11), on both branches
// of Phi_s and across the hold; 0 below the hold and in the smooth limit.
TEST(FlowFactors, SlopesMatchCentralDifferences) {
  constexpr double kRelTol = 1e-6;
  const double e = 1e-5;
  for (double H = 0.55; H <= 9.0; H += 0.0625) {
    if (std::abs(H - 5.0) < 2 * e) continue;  // (Phi_s's fit has a kink at 5)
    const double fx = (flow::phi_x(H + e) - flow::phi_x(H - e)) / (2 * e);
    const double fs = (flow::Phi_s(H + e) - flow::Phi_s(H - e)) / (2 * e);
    EXPECT_NEAR(flow::phi_x_slope(H), fx, kRelTol * std::abs(fx) + 1e-12) << "H=" << H;
    EXPECT_NEAR(flow::Phi_s_slope(H), fs, kRelTol * std::abs(fs) + 1e-12) << "H=" << H;
  }
  for (double H = -3.0; H <= 8.0; H += 0.125) {
    const double h = H * kSigma, dh = 1e-5 * kSigma;
    const double fc = (flow::phi_c(h + dh, kSigma) - flow::phi_c(h - dh, kSigma)) / (2 * dh);
    // plus the difference's roundoff (phi_c <= 1): 4 eps / (2 dh), ~1e-10 of the peak slope
    const double roundoff = 4 * std::numeric_limits<double>::epsilon() / (2 * dh);
    EXPECT_NEAR(flow::phi_c_slope(h, kSigma), fc, kRelTol * std::abs(fc) + roundoff) << "H=" << H;
  }
  EXPECT_EQ(flow::phi_x_slope(0.3), 0.0);
  EXPECT_EQ(flow::Phi_s_slope(0.3), 0.0);
  EXPECT_EQ(flow::phi_x_slope(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(flow::Phi_s_slope(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(flow::phi_c_slope(1e-6, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(flow::phi_x_slope(std::numeric_limits<double>::quiet_NaN())));
}
