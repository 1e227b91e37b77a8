#include "egmopt/design_space.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "egm/design_io.hpp"
#include "egm/input_error.hpp"

namespace egmopt {

const std::vector<VariableKind>& variable_kinds() {
  static const std::vector<VariableKind> kinds = {
      {"hp_area_mm2", "mm^2", "HP balance area A", 1e-3, 1e6},
      {"hp_area_ratio", "-", "HP balance area over the base design's, A/A_ref", 1e-3, 10},
      {"hp_force_x_mm", "mm", "X of the HP balance force point", -1e3, 1e3},
      {"hp_force_y_mm", "mm", "Y of the HP balance force point", -1e3, 1e3},
      {"hp_force_y_ratio", "-", "Y of the HP balance force point over the base design's, Y/Y_ref", -10, 10},
      {"step_fraction", "-", "land fraction of the gear tooth width (step shaping)", 0, 0.999},
      {"wedge_depth_um", "um", "wedge depth at the tooth's leading edge", 0, 25},
  };
  return kinds;
}

namespace {
const VariableKind* find_kind(const std::string& name) {
  for (const auto& k : variable_kinds())
    if (k.name == name) return &k;
  return nullptr;
}
constexpr double kMm = 1e-3, kUm = 1e-6;
}  // namespace

DesignSpace::DesignSpace(egm::Design base, std::vector<Variable> vars) : base_(std::move(base)), vars_(std::move(vars)) {
  std::set<std::string> names;
  for (auto& v : vars_) {
    const VariableKind* k = find_kind(v.name);
    if (!k) {
      std::string list;
      for (const auto& kk : variable_kinds()) list += (list.empty() ? "" : ", ") + kk.name;
      throw std::invalid_argument("unknown design variable \"" + v.name + "\" (expected one of: " + list + ")");
    }
    if (!names.insert(v.name).second) throw std::invalid_argument("design variable \"" + v.name + "\" given twice");
    if (!(v.lower < v.upper))
      throw std::invalid_argument("design variable \"" + v.name + "\": expected lower < upper");
    if (v.lower < k->lo || v.upper > k->hi)
      throw std::invalid_argument("design variable \"" + v.name + "\": bounds must lie in [" + std::to_string(k->lo) +
                                  ", " + std::to_string(k->hi) + "] " + k->unit);
    v.unit = k->unit;
  }
  if ((names.count("hp_area_mm2") && names.count("hp_area_ratio")) ||
      (names.count("hp_force_y_mm") && names.count("hp_force_y_ratio")))
    throw std::invalid_argument("design variables: give a quantity either absolute or as a ratio, not both");
  const bool balance_variable = names.count("hp_area_mm2") || names.count("hp_area_ratio") ||
                                names.count("hp_force_x_mm") || names.count("hp_force_y_mm") ||
                                names.count("hp_force_y_ratio");
  if (balance_variable && !base_.bushing.balance.hp_region_m.pts.empty())
    throw std::invalid_argument(
        "design variables A, X, Y: the base design draws its HP balance as a seal region (hp_region_mm); the "
        "variables move an area about a point only (a mapping of A and Y onto the region is not built yet)");
  if (names.count("hp_force_y_ratio") && base_.bushing.balance.hp_point_m.y == 0)
    throw std::invalid_argument("design variable \"hp_force_y_ratio\": the base design's Y is 0, use hp_force_y_mm");
}

std::vector<double> DesignSpace::to_physical(const std::vector<double>& u) const {
  std::vector<double> x(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) x[i] = vars_[i].lower + u[i] * (vars_[i].upper - vars_[i].lower);
  return x;
}

std::vector<double> DesignSpace::to_normalized(const std::vector<double>& x) const {
  std::vector<double> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) u[i] = (x[i] - vars_[i].lower) / (vars_[i].upper - vars_[i].lower);
  return u;
}

std::vector<double> DesignSpace::nominal() const {
  std::vector<double> x;
  const auto& b = base_.bushing.balance;
  for (const auto& v : vars_) {
    if (v.name == "hp_area_mm2") x.push_back(b.hp_area_m2 / (kMm * kMm));
    else if (v.name == "hp_area_ratio" || v.name == "hp_force_y_ratio") x.push_back(1.0);
    else if (v.name == "hp_force_x_mm") x.push_back(b.hp_point_m.x / kMm);
    else if (v.name == "hp_force_y_mm") x.push_back(b.hp_point_m.y / kMm);
    else if (v.name == "step_fraction") x.push_back(base_.shaping.step_fraction);
    else if (v.name == "wedge_depth_um") x.push_back(base_.shaping.wedge_depth_m / kUm);
  }
  return x;
}

egm::Design DesignSpace::apply(const std::vector<double>& x) const {
  if (x.size() != vars_.size())
    throw std::invalid_argument("DesignSpace::apply: " + std::to_string(x.size()) + " values for " +
                                std::to_string(vars_.size()) + " variables");
  egm::Design d = base_;
  auto& b = d.bushing.balance;
  const auto& b0 = base_.bushing.balance;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::string& n = vars_[i].name;
    if (n == "hp_area_mm2") b.hp_area_m2 = x[i] * kMm * kMm;
    else if (n == "hp_area_ratio") b.hp_area_m2 = x[i] * b0.hp_area_m2;
    else if (n == "hp_force_x_mm") b.hp_point_m.x = x[i] * kMm;
    else if (n == "hp_force_y_mm") b.hp_point_m.y = x[i] * kMm;
    else if (n == "hp_force_y_ratio") b.hp_point_m.y = x[i] * b0.hp_point_m.y;
    else if (n == "step_fraction") d.shaping.step_fraction = x[i];
    else if (n == "wedge_depth_um") d.shaping.wedge_depth_m = x[i] * kUm;
  }
  // What the design reader checks of the balance, for the changed values.
  const auto fail = [&](const std::string& what) {
    char v[200];
    std::snprintf(v, sizeof v, "design variables (A = %.6g mm^2, X = %.6g mm, Y = %.6g mm): ", b.hp_area_m2 / (kMm * kMm),
                  b.hp_point_m.x / kMm, b.hp_point_m.y / kMm);
    throw egm::InputError(base_.source_path + ": " + v + what);
  };
  const double face = d.bushing.outline_m.area();
  if (b.hp_area_m2 + b.lp_area_m2 > face)
    fail("HP + LP balance areas exceed the bushing's back face (" + std::to_string(face / (kMm * kMm)) + " mm^2)");
  if (!d.bushing.outline_m.contains(b.hp_point_m)) fail("the HP balance force point lies outside the bushing outline");
  egm::validate_design(d);
  return d;
}

toml::table DesignSpace::apply_toml(const toml::table& base_file, const std::vector<double>& x) const {
  const egm::Design d = apply(x);
  toml::table t = base_file;
  const auto& b = d.bushing.balance;
  auto* bal = t["bushing"]["balance"].as_table();
  if (!bal) throw std::invalid_argument("apply_toml: the base design file has no [bushing.balance] table");
  if (b.hp_region_m.pts.empty()) {  // (a drawn region is not a variable: it stays as the base file has it)
    bal->insert_or_assign("hp_area_mm2", b.hp_area_m2 / (kMm * kMm));
    bal->insert_or_assign("hp_force_point_mm", toml::array{b.hp_point_m.x / kMm, b.hp_point_m.y / kMm});
  }
  if (!t.contains("shaping")) t.insert("shaping", toml::table{});
  auto* sh = t["shaping"].as_table();
  sh->insert_or_assign("step_fraction", d.shaping.step_fraction);
  sh->insert_or_assign("wedge_depth_um", d.shaping.wedge_depth_m / kUm);
  // Relative paths of tables a design refers to were relative to the base file.
  const std::filesystem::path dir = std::filesystem::absolute(base_.source_path).parent_path();
  for (const char* table : {"tooth_space_pressure", "contact"}) {
    if (auto* tt = t[table].as_table())
      for (auto&& [k, v] : *tt)
        if (auto* s = v.as_string(); s && std::string_view(k.str()).ends_with("_csv")) {
          std::filesystem::path p(s->get());
          if (p.is_relative()) *s = (dir / p).lexically_normal().string();
        }
  }
  return t;
}

}  // namespace egmopt
