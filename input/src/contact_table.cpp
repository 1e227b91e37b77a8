// The contact law's table (egm/table_readers.hpp): a CSV with a header
// naming the columns h_over_sigma, p_over_Estar, area_fraction (any order,
// other columns ignored), blank and '#' lines skipped.
#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "egm/input_error.hpp"
#include "egm/table_readers.hpp"

namespace egm {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') { f.push_back(cur); cur.clear(); } else if (ch != '\r') { cur += ch; }
  }
  f.push_back(cur);
  for (auto& s : f) {  // trim blanks
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return f;
}

bool parse_double(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

}  // namespace

ContactTable parse_contact_table(std::string_view csv, const std::string& path) {
  ContactTable t;
  std::vector<double>&hs = t.h_over_sigma, &ps = t.p_over_estar, &af = t.area_fraction;
  auto fail = [&path](int line, const std::string& what) {
    throw InputError(path + ":" + std::to_string(line) + ": " + what);
  };
  std::istringstream in{std::string(csv)};
  static const char* kCols[3] = {"h_over_sigma", "p_over_Estar", "area_fraction"};
  const std::string expected_header = "expected a header naming the columns h_over_sigma,p_over_Estar,area_fraction";
  int col[3] = {-1, -1, -1};
  std::size_t n_fields = 0;
  bool have_header = false;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> f = split(line);
    if (!have_header) {
      for (std::size_t i = 0; i < f.size(); ++i)
        for (int c = 0; c < 3; ++c)
          if (f[i] == kCols[c]) {
            if (col[c] >= 0) fail(lineno, expected_header + " (column '" + kCols[c] + "' appears twice)");
            col[c] = static_cast<int>(i);
          }
      for (int c = 0; c < 3; ++c)
        if (col[c] < 0) fail(lineno, expected_header + " (missing column '" + kCols[c] + "')");
      n_fields = f.size();
      have_header = true;
      continue;
    }
    if (f.size() != n_fields)
      fail(lineno, "expected " + std::to_string(n_fields) + " comma-separated fields as in the header, got " +
                       std::to_string(f.size()));
    double v[3];
    for (int c = 0; c < 3; ++c)
      if (!parse_double(f[col[c]], v[c]))
        fail(lineno, std::string("expected a finite number for ") + kCols[c] + ", got '" + f[col[c]] + "'");
    if (!hs.empty() && !(v[0] > hs.back()))
      fail(lineno, "expected h_over_sigma to increase strictly (" + num(v[0]) + " after " + num(hs.back()) + ")");
    // p_c / E* beyond 1 is no contact law (hardness caps it near 0.1); unbounded,
    // E* x 1e308 overflowed to an infinite contact pressure (fuzz/contact_table_fuzz).
    if (v[1] < 0 || v[1] > 1) fail(lineno, "expected p_over_Estar in [0, 1], got " + num(v[1]));
    if (v[2] < 0 || v[2] > 1) fail(lineno, "expected area_fraction in [0, 1], got " + num(v[2]));
    hs.push_back(v[0]);
    ps.push_back(v[1]);
    af.push_back(v[2]);
  }
  if (!have_header) fail(std::max(lineno, 1), expected_header + " (file is empty)");
  if (hs.size() < 2) fail(lineno, "expected at least 2 data rows, got " + std::to_string(hs.size()));
  return t;
}

}  // namespace egm
