#pragma once
// Asperity contact laws (docs/model.md §8, seed §3.1.2-3.1.5) behind one
// interface: nominal contact pressure and real-area fraction as functions of
// the nominal gap h for Gaussian rough surfaces of composite RMS sigma.
// The seed's Lee & Ren regression is not printed in it; we provide
// Greenwood-Tripp (elastic, exact closed forms), an elastic-plastic law capped
// by the softer material's hardness, and a tabulated law read from CSV.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "egm/design.hpp"  // ContactTable
#include "egm/structured_grid.hpp"

namespace egm {

struct ContactState {
  double pressure_pa = 0;       // nominal contact pressure p_c (force / nominal area)
  double area_fraction = 0;     // real contact area / nominal area, in [0, 1]
};

class ContactLaw {
 public:
  virtual ~ContactLaw() = default;
  // At nominal gap h (m); h may be <= 0 (deep contact).
  virtual ContactState at(double h_m) const = 0;
  virtual std::string name() const = 0;
  // E* (Pa) the law scales with; contact_field counts a cell as "in contact"
  // where p_c > 1e-9 E* (where p_c > 0 if this is 0).
  virtual double composite_modulus_pa() const { return 0.0; }
};

// Greenwood-Tripp integrals for Gaussian heights (exact):
// F_2(l) = ((l^2+1)/2) erfc(l/sqrt2) - (l/sqrt(2 pi)) exp(-l^2/2);
// F_5/2(l) = (1/(8 sqrt pi)) exp(-l^2/4) l^(3/2) [(2l^2+3) K_3/4(l^2/4) - (2l^2+5) K_1/4(l^2/4)]
// for l > 0, continued for l < 1e-3 by numerical quadrature of
// F_n(l) = (1/sqrt(2 pi)) int_l^inf (s - l)^n exp(-s^2/2) ds.
// F_2's closed form holds for every real l. Both return exactly 0 for l > 37
// (below 1e-300) and NaN for NaN.
double greenwood_tripp_F2(double l);
double greenwood_tripp_F52(double l);

struct ContactParams {
  std::string model = "greenwood_tripp";  // "greenwood_tripp" | "elastic_plastic" | "table"
  double sigma_m = 0;               // composite RMS roughness
  double eta_beta_sigma = 0.04;     // asperity density x radius x sigma, typical 0.03-0.05
  double sigma_over_beta = 0.01;    // sigma / asperity radius, typical 1e-3 to 1e-2
  double composite_modulus_pa = 0;  // E*: 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double hardness_pa = 0;           // of the softer surface (elastic-plastic cap)
  ContactTable table;               // model "table": its rows (input: egm/contact_table.hpp)
  std::string table_path;           // and the file they came from (for its name)
  double poisson_ratio = 0.3;       // of the softer surface: yield factor K = 0.454 + 0.41 nu
                                    // (Chang-Etsion-Bogy 1987), elastic-plastic only, [0, 0.5)
};

// The law named by p.model (src/contact.cpp documents each):
//   "greenwood_tripp": elastic GT, a_r capped at 1;
//   "elastic_plastic": GT's asperity-pair integral with the Zhao-Maietta-Chang
//     (2000) asperity law, yield onset w1 = (pi K H/(2E*))^2 beta/2 with
//     K = 0.454 + 0.41 nu (Chang-Etsion-Bogy 1987); p_c <= hardness, a_r <= 1;
//     GT exactly when the hardness is large;
//   "table": CSV, linear in h/sigma, held at both ends.
// Throws InputError for bad parameters, an unknown model (listing the valid
// ones) and a bad table.
std::unique_ptr<ContactLaw> make_contact_law(const ContactParams& p);

// Contact on a film grid: per cell pressure, real-area fraction, friction
// stress mu_f p_c opposing the sliding velocity, and contact heat mu_f p_c |U|;
// total force and its point (grid coordinates as in film_force).
struct ContactField {
  std::vector<double> pressure_pa, area_fraction, tau_xi_pa, tau_eta_pa, heat_w_per_m2;
  double force_n = 0, x_m = 0, y_m = 0;
  double friction_power_w = 0;      // sum mu_f p_c |U| dA
  double contact_area_fraction = 0; // of the film area with p_c > 0
};
// cells: which cells to include (true = film); areas per cell (m^2); h and U per cell.
ContactField contact_field(const StructuredGrid& g, const std::vector<char>& include,
                           const std::vector<double>& area_m2, const std::vector<double>& h_m,
                           const std::vector<double>& u_xi, const std::vector<double>& u_eta,
                           const ContactLaw& law, double friction_coefficient);

}  // namespace egm
