#pragma once
// The design variables an optimization study varies (docs/model.md §14) and how a
// vector of their values becomes a Design: a base design with some of its
// values changed. Variables are known by name; each has a unit and bounds.
// Algorithms work in normalised coordinates u in [0, 1]^n (u = 0 at the lower
// bound, 1 at the upper); to_physical / to_normalized convert.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "egm/design.hpp"

namespace egmopt {

// One kind of variable the optimizer knows (see variable_kinds()).
struct VariableKind {
  std::string name;      // e.g. "hp_area_ratio"
  std::string unit;      // "mm^2", "-", "um", ...
  std::string meaning;   // one line for errors and the README
  double lo, hi;         // physically admissible range (bounds must lie inside)
};
// Every variable a study may name:
//   hp_area_mm2       HP balance area A                         mm^2
//   hp_area_ratio     A / A_ref (A_ref = the base design's A)   -
//   hp_force_x_mm     X of the HP balance force point            mm
//   hp_force_y_mm     Y of the HP balance force point            mm
//   hp_force_y_ratio  Y / Y_ref (Y_ref = the base design's Y)    -
//   step_fraction     land fraction of the gear tooth (shaping)  -
//   wedge_depth_um    wedge depth at the tooth's leading edge    um
const std::vector<VariableKind>& variable_kinds();

struct Variable {
  std::string name;      // one of variable_kinds()
  std::string unit;
  double lower = 0, upper = 1;
};

class DesignSpace {
 public:
  DesignSpace() = default;
  // Throws std::invalid_argument if a name is unknown, repeated, or the bounds
  // are empty or outside the kind's admissible range (the study reader turns
  // these into InputErrors naming the file and key first).
  DesignSpace(egm::Design base, std::vector<Variable> vars);

  std::size_t dimension() const { return vars_.size(); }
  const std::vector<Variable>& variables() const { return vars_; }
  const egm::Design& base() const { return base_; }

  std::vector<double> to_physical(const std::vector<double>& u) const;
  std::vector<double> to_normalized(const std::vector<double>& x) const;
  // The base design's own values of the variables (physical units).
  std::vector<double> nominal() const;
  // The base design with the variables set to x (physical units); the result
  // is re-validated (egm::validate_design) and InputError is thrown if the
  // changed design is not a valid machine (e.g. balance area > back face).
  egm::Design apply(const std::vector<double>& x) const;
  // The same change applied to the base design's TOML text (for writing a
  // design file per front point); relative file paths are made absolute.
  toml::table apply_toml(const toml::table& base_file, const std::vector<double>& x) const;

 private:
  egm::Design base_;
  std::vector<Variable> vars_;
};

}  // namespace egmopt
