// Fuzz target: tooth-space pressure tables (CSV travel_angle_deg,p_norm;
// egm::parse_tooth_space_pressure_table). An accepted table is also
// interpolated (egm::tooth_space_pressure) on the Case 1B pump over a pitch,
// which must give finite pressures within the table's range.
#include <algorithm>
#include <cmath>

#include "egm/design_io.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/nonexistent/egm-fuzz/tsv.csv";
  static const egm::Design base = egm::load_design(EGM_SOURCE_DIR "/designs/case1b.toml");
  static const egm::GearPair pair(base.gears);
  egm::Design d = base;
  egm::ToothSpacePressureModel& m = d.tooth_space_pressure;
  try {
    egm::parse_tooth_space_pressure_table(egm_fuzz::text_of(data, size), path, m);
  } catch (const egm::InputError& e) {
    egm_fuzz::check_message(e, path);
    return 0;
  }
  m.kind = egm::ToothSpacePressureModel::Kind::Table;
  egm::OperatingCondition op;
  op.inlet_pressure_pa = 1e5;
  op.outlet_pressure_pa = 101e5;
  const double lo = *std::min_element(m.table_p_norm.begin(), m.table_p_norm.end());
  const double hi = *std::max_element(m.table_p_norm.begin(), m.table_p_norm.end());
  const int z = pair.gear().teeth();
  for (int gear = 0; gear < 2; ++gear)
    for (int k = 0; k < z; ++k)
      for (double phi : {0.0, 0.3, 1.0, 2.0}) {
        const double p = egm::tooth_space_pressure(d, pair, gear, phi, k, 0, op);
        const double pn = (p - op.inlet_pressure_pa) / (op.outlet_pressure_pa - op.inlet_pressure_pa);
        egm_fuzz::check(std::isfinite(p) && pn >= lo - 1e-9 && pn <= hi + 1e-9,
                        "interpolated tooth-space pressure outside the table's range");
      }
  return 0;
}
