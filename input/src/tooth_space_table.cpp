// The tooth-space pressure table (egm/table_readers.hpp): rows of
// travel_angle_deg,p_norm (an optional first header line), '#' lines skipped.
#include <sstream>
#include <string>

#include "egm/input_error.hpp"
#include "egm/table_readers.hpp"

namespace egm {

void parse_tooth_space_pressure_table(std::string_view csv, const std::string& path, ToothSpacePressureModel& m) {
  m.table_angle_rad.clear();
  m.table_p_norm.clear();
  std::istringstream in{std::string(csv)};
  std::string line;
  int lineno = 0;
  double last = -1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double a, v;
    char comma;
    if (!(ls >> a >> comma >> v) || comma != ',') {
      if (lineno == 1) continue;  // header
      throw InputError(path + ":" + std::to_string(lineno) +
                       ": expected 'travel_angle_deg,p_norm' with two numbers");
    }
    if (a <= last || a < 0 || a > 360)
      throw InputError(path + ":" + std::to_string(lineno) +
                       ": travel_angle_deg must increase strictly within [0, 360]");
    if (v < -0.5 || v > 1.5)
      throw InputError(path + ":" + std::to_string(lineno) +
                       ": p_norm expected in [-0.5, 1.5] (0 = inlet, 1 = outlet)");
    last = a;
    m.table_angle_rad.push_back(a * kPi / 180.0);
    m.table_p_norm.push_back(v);
  }
  if (m.table_angle_rad.size() < 2)
    throw InputError(path + ": tooth-space pressure table needs at least 2 rows");
}

}  // namespace egm
