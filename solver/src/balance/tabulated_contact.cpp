#include "balance/tabulated_contact.hpp"

namespace egm::march {

TabulatedContact::TabulatedContact(const ContactLaw& law, double sigma) : sigma_(sigma) {
  h0_ = -4.0;
  dH_ = (kHmax - h0_) / (kN - 1);
  p_.resize(kN);
  a_.resize(kN);
  for (int k = 0; k < kN; ++k) {
    const ContactState s = law.at((h0_ + k * dH_) * sigma);
    p_[k] = s.pressure_pa;
    a_[k] = s.area_fraction;
  }
}

}  // namespace egm::march
