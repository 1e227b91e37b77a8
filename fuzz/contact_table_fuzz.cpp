// Fuzz target: contact-law tables (CSV h_over_sigma,p_over_Estar,area_fraction;
// egm::parse_contact_table, then the law of its rows). An accepted table is also evaluated across and
// beyond its range: contact pressure finite and >= 0, area fraction in [0, 1].
#include <cmath>
#include <limits>

#include "egm/contact.hpp"
#include "egm/table_readers.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/nonexistent/egm-fuzz/contact.csv";
  egm::ContactParams p;
  p.model = "table";
  p.sigma_m = 1e-6;
  p.composite_modulus_pa = 1.15e11;
  p.table_path = path;
  try {
    p.table = egm::parse_contact_table(egm_fuzz::text_of(data, size), path);
    const auto law = egm::make_contact_law(p);
    for (double s : {-1e3, -1.0, 0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 10.0, 1e6,
                     std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      const egm::ContactState c = law->at(s * p.sigma_m);
      egm_fuzz::check(std::isfinite(c.pressure_pa) && c.pressure_pa >= 0, "contact pressure not finite and >= 0");
      egm_fuzz::check(c.area_fraction >= 0 && c.area_fraction <= 1, "area fraction outside [0, 1]");
    }
  } catch (const egm::InputError& e) {
    egm_fuzz::check_message(e, path);
  }
  return 0;
}
