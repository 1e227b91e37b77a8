// The design's asperity contact law (egm/fixed_gap.hpp, docs/model.md §8).
#include <cmath>
#include <memory>

#include "egm/fixed_gap.hpp"

namespace egm {

std::unique_ptr<ContactLaw> design_contact_law(const Design& d) {
  const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  if (!(sig > 0)) return nullptr;
  ContactParams cp;
  cp.model = d.contact.model;
  cp.sigma_m = sig;
  cp.eta_beta_sigma = d.contact.eta_beta_sigma;
  cp.sigma_over_beta = d.contact.sigma_over_beta;
  const Material& m1 = d.gears.material;
  const Material& m2 = d.bushing.materials.back().material;  // the face layer if there is one
  cp.composite_modulus_pa = 1.0 / ((1 - m1.poisson_ratio * m1.poisson_ratio) / m1.youngs_modulus_pa +
                                   (1 - m2.poisson_ratio * m2.poisson_ratio) / m2.youngs_modulus_pa);
  const Material& soft = m1.hardness_pa < m2.hardness_pa ? m1 : m2;
  cp.hardness_pa = soft.hardness_pa;
  cp.poisson_ratio = soft.poisson_ratio;
  cp.table_path = d.contact.table_path;
  cp.table = d.contact.table;
  return make_contact_law(cp);
}

}  // namespace egm
