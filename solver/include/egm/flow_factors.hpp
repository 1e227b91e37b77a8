#pragma once
// Average-flow (Patir-Cheng) flow and shear factors for isotropic Gaussian
// surfaces (gamma = 1), and the gap compliance h_T (docs/model.md §4).
// H = h / sigma, sigma the composite RMS roughness. Below H = 0.5 the fits are
// invalid: they are held at their H = 0.5 values. For sigma == 0 (smooth) use
// the H -> infinity limits, which these functions return for H = +inf.

namespace egm::flow {

inline constexpr double kMinValidH = 0.5;

double phi_x(double H);    // pressure flow factor, 1 - 0.90 exp(-0.56 H)
double Phi_s(double H);    // shear flow factor (before the roughness-ratio sign factor)
double phi_f(double H);    // shear stress factor (Couette)
// phi_f with an explicit cut-off eps* of the ln((z+1)/eps*) term (H <= 3 branch).
// phi_f(H) uses kPhiFEpsStar; some codes use 1/300 (docs/model.md §4).
inline constexpr double kPhiFEpsStar = 0.0033;
double phi_f(double H, double eps_star);
double phi_fp(double H);   // shear stress factor (Poiseuille), 1 - 1.40 exp(-0.66 H)
double Phi_fs(double H);   // shear stress factor (roughness), before the ratio factor

// Expected local gap of Gaussian surfaces (m): (h/2)(1+erf(H/sqrt2)) + sigma/sqrt(2pi) exp(-H^2/2).
// sigma == 0 gives h_T = max(h, 0).
double gap_compliance_hT(double h_m, double sigma_m);
// d h_T / d h = (1 + erf(H/sqrt 2)) / 2; 1 for sigma == 0, h > 0.
double phi_c(double h_m, double sigma_m);

// Slopes for the film's gap sensitivities (analytic; 0 below the hold at
// H = 0.5 and in the smooth limit H = +inf): d phi_x / dH, d Phi_s / dH, and
// d phi_c / dh = exp(-H^2/2) / (sigma sqrt(2 pi)) (0 for sigma == 0).
double phi_x_slope(double H);
double Phi_s_slope(double H);
double phi_c_slope(double h_m, double sigma_m);

// All of the film's factors at one gap h (m), each with the value the
// functions above give (the same formulas; the exponentials and erfc they
// share computed once: the film's discretisation evaluates them per cell and
// solve). Slopes only with `slopes`; for sigma == 0, Phi_s and its slope are 0.
struct FilmFactors {
  double phi_x = 1, phi_x_slope = 0;    // of H
  double Phi_s = 0, Phi_s_slope = 0;    // of H
  double hT = 0, phi_c = 1, phi_c_slope = 0;  // of h (m)
};
FilmFactors film_factors(double h_m, double sigma_m, bool slopes);

// (sigma1^2 - sigma2^2) / sigma^2 with sigma1 the moving (gear) surface; 0 if both are 0.
double roughness_ratio(double sigma1_m, double sigma2_m);

}  // namespace egm::flow
