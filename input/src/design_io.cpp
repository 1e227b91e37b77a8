#include "egm/design_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "egm/balance_region.hpp"
#include "egm/gear.hpp"
#include "egm/table_readers.hpp"
#include "egm/text_input.hpp"
#include "egm/toml_reader.hpp"

namespace egm {

namespace {

constexpr double kMm = 1e-3, kUm = 1e-6, kBar = 1e5, kDeg = kPi / 180.0, kGPa = 1e9;

Material read_material(const TomlReader& t) {
  Material m;
  m.name = t.string_or("name", "", "material name");
  m.youngs_modulus_pa = t.number("youngs_modulus_gpa", Range::open_closed(0, 1000), "Young's modulus in GPa") * kGPa;
  m.poisson_ratio = t.number("poisson_ratio", {0, 0.5, false, true}, "Poisson's ratio");
  m.hardness_pa = t.number("hardness_gpa", Range::open_closed(0, 50), "indentation hardness in GPa") * kGPa;
  m.thermal_conductivity_w_per_mk =
      t.number_or("thermal_conductivity_w_per_mk", 50.0, Range::open_closed(0, 1000), "W/(m K)");
  m.thermal_expansion_per_k =
      t.number_or("thermal_expansion_per_k", 1.2e-5, Range::closed(0, 1e-3), "1/K");
  t.finish();
  return m;
}

void read_tsv_table(const TomlReader& t, ToothSpacePressureModel& m, const std::string& design_path) {
  const std::string rel = t.string("table_csv", "CSV file of travel_angle_deg,p_norm");
  std::filesystem::path p(rel);
  if (p.is_relative()) p = std::filesystem::path(design_path).parent_path() / p;
  m.table_path = p.string();
  std::ifstream in(p);
  if (!in) t.fail("table_csv", "cannot open tooth-space pressure table '" + p.string() + "'");
  parse_tooth_space_pressure_table(read_bounded(in, m.table_path, "tooth-space pressure table"), m.table_path, m);
}

// [machine]: name, interfaces, balance (symmetric or asymmetric), displacement.
void read_machine(const TomlReader& m, Design& d) {
  d.name = m.string("name", "machine name");
  d.interfaces = m.integer_or("interfaces", 2, 1, 8, "number of identical lateral interfaces");
  d.balance = m.choice_or_of("balance", Design::MachineBalance::Symmetric, Design::kBalances);
  if (d.asymmetric() && d.interfaces != 2)
    m.fail(m.has("interfaces") ? "interfaces" : "balance",
           "an asymmetric machine has exactly 2 lateral interfaces (a floating bushing and a solid bearing); expected "
           "interfaces = 2, got " + std::to_string(d.interfaces));
  d.stated_displacement_m3 =
      m.number("displacement_cc", Range::open_closed(0, 1e5), "displacement in cm^3/rev") * 1e-6;
  m.finish();
}

// [gears]: the involute pair (docs/model.md §1), its face, rotation, roughness and material.
void read_gears(const TomlReader& g, GearSpec& s) {
  s.teeth = g.integer("teeth", 6, 80, "number of teeth of each gear");
  s.module_m = g.number("module_mm", Range::open_closed(0, 50), "module in mm") * kMm;
  s.pressure_angle_rad = g.number_or("pressure_angle_deg", 20.0, {5, 40, false, false}, "pressure angle in degrees") * kDeg;
  s.addendum_coeff = g.number_or("addendum_coeff", 1.0, Range::open_closed(0, 2), "addendum / module");
  s.dedendum_coeff = g.number_or("dedendum_coeff", 1.25, Range::open_closed(0, 2.5), "dedendum / module");
  s.profile_shift = g.number_or("profile_shift", 0.0, Range::closed(-1, 1.5), "profile shift coefficient x");
  s.face_width_m = g.number("face_width_mm", Range::open_closed(0, 500), "face width in mm") * kMm;
  s.bore_radius_m = g.number("bore_radius_mm", Range::open_closed(0, 500), "shaft/bore radius in mm") * kMm;
  s.centre_distance_m = g.number_or("centre_distance_mm", 0.0, Range::closed(0, 2000),
                                    "working centre distance in mm (0 = from the profile shift)") * kMm;
  s.rotation_sign = g.choice_or("rotation", "ccw", {"ccw", "cw"}) == "ccw" ? +1 : -1;
  s.roughness_rq_m = g.number("roughness_rq_um", Range::closed(0, 20), "RMS roughness of the gear face in um") * kUm;
  s.material = read_material(g.table("material"));
  g.finish();
}

// The bushing's face outline: a twin circle of a radius, or a polygon.
Polygon read_outline(const TomlReader& b, const GearPair& pair) {
  const bool has_r = b.has("outline_radius_mm"), has_p = b.has("outline_mm");
  if (has_r == has_p)
    b.fail(has_p ? "outline_radius_mm" : "", "give exactly one of outline_radius_mm (twin circle) or outline_mm (polygon)");
  Polygon outline;
  if (has_r) {
    const double rb = b.number("outline_radius_mm", Range::positive(), "radius of the twin-circle outline in mm") * kMm;
    if (rb < pair.gear().tip_radius())
      b.fail("outline_radius_mm", "expected at least the tip radius " +
                                      std::to_string(pair.gear().tip_radius() / kMm) + " mm");
    outline = twin_circle_outline(pair.centre_distance(), rb);
  } else {
    for (Vec2 v : b.points("outline_mm", "bushing face outline in mm")) outline.pts.push_back(v * kMm);
    if (outline.pts.size() < 3) b.fail("outline_mm", "expected at least 3 points");
  }
  return outline;
}

// [[bushing.materials]]: the body first, then an optional face layer.
std::vector<MaterialRegion> read_bushing_materials(const TomlReader& b) {
  std::vector<MaterialRegion> materials;
  for (const TomlReader& mr : b.tables("materials")) {
    MaterialRegion reg;
    reg.region = mr.choice("region", {"body", "face"});
    reg.thickness_m = mr.number_or("thickness_mm", 0.0, Range::non_negative(), "layer thickness in mm") * kMm;
    reg.material = read_material(mr.table("material"));
    mr.finish();
    materials.push_back(reg);
  }
  if (materials.empty() || materials.front().region != "body")
    b.fail("materials", "expected at least one [[bushing.materials]] entry, the first with region = \"body\"");
  return materials;
}

// One [[bushing.grooves]] entry: its name, kind and polygon inside the outline.
Groove read_groove(const TomlReader& gr, const Polygon& outline) {
  Groove g;
  g.name = gr.string_or("name", "groove", "groove name");
  g.kind = gr.choice_of("kind", kGrooveKinds);
  for (Vec2 v : gr.points("polygon_mm", "groove outline in mm, bushing frame")) g.polygon_m.pts.push_back(v * kMm);
  if (g.polygon_m.pts.size() < 3) gr.fail("polygon_mm", "expected at least 3 points");
  for (Vec2 v : g.polygon_m.pts)
    if (!outline.contains(v)) {
      std::ostringstream os;
      os << "vertex (" << v.x / kMm << ", " << v.y / kMm << ") mm lies outside the bushing outline";
      gr.fail("polygon_mm", os.str());
    }
  gr.finish();
  return g;
}

// A balance region's seal contour (key: hp_region_mm or lp_region_mm), checked
// as a region on the back (egm/balance_region.hpp); its area and centroid.
Polygon read_balance_region(const TomlReader& bal, const char* key, const Polygon& outline, const GearPair& pair,
                            double* area_m2, Vec2* centroid_m) {
  Polygon region;
  for (Vec2 v : bal.points(key, "seal contour of the balance region in mm, bushing frame")) region.pts.push_back(v * kMm);
  if (const std::string why = balance_region_error(region, outline, pair); !why.empty()) bal.fail(key, why);
  *area_m2 = region.area();
  *centroid_m = region.centroid();
  return region;
}

// One balance area: the region (region_key) or the area and its point;
// exactly one of the two.
void read_balance_area(const TomlReader& bal, const char* region_key, const char* area_key, const char* point_key,
                       const Polygon& outline, const GearPair& pair, Polygon* region, double* area_m2, Vec2* point_m) {
  if (bal.has(region_key)) {
    for (const char* k : {area_key, point_key})
      if (bal.has(k))
        bal.fail(k, std::string("expected either ") + region_key + " or " + area_key + " with " + point_key + ", not both");
    *region = read_balance_region(bal, region_key, outline, pair, area_m2, point_m);
    return;
  }
  const bool hp = std::string_view(area_key).starts_with("hp");
  *area_m2 = bal.number(area_key, hp ? Range::positive() : Range::non_negative(),
                        hp ? "HP balance area A in mm^2" : "LP balance area in mm^2") * kMm * kMm;
  *point_m = bal.pair(point_key, hp ? "point (X, Y) of the HP balance force in mm"
                                    : "centroid of the LP balance area in mm") * kMm;
  if (!outline.contains(*point_m)) bal.fail(point_key, "expected a point inside the bushing outline");
}

// [bushing.balance]: the HP and LP balance areas on the back and their points
// (docs/model.md §11), inside the outline and together smaller than the face;
// drawn as seal regions, the two must not overlap.
Balance read_balance(const TomlReader& bal, const Polygon& outline, const GearPair& pair) {
  Balance b;
  read_balance_area(bal, "hp_region_mm", "hp_area_mm2", "hp_force_point_mm", outline, pair, &b.hp_region_m,
                    &b.hp_area_m2, &b.hp_point_m);
  read_balance_area(bal, "lp_region_mm", "lp_area_mm2", "lp_centroid_mm", outline, pair, &b.lp_region_m,
                    &b.lp_area_m2, &b.lp_point_m);
  if (const double both = overlap_area_m2(b.hp_region_m, b.lp_region_m); both > 1e-12)
    bal.fail("lp_region_mm", "the LP region overlaps the HP region (" + std::to_string(both / (kMm * kMm)) + " mm^2)");
  b.lp_pressure_fraction =
      bal.number_or("lp_pressure_percent", 0.0, Range::closed(0, 100),
                    "pressure on the LP area, percent of the way from inlet to outlet pressure") / 100;
  const double face_area = outline.area();
  if (b.hp_area_m2 + b.lp_area_m2 > face_area)
    bal.fail("hp_area_mm2", "HP + LP balance areas exceed the bushing's back face (" +
                                std::to_string(face_area / (kMm * kMm)) + " mm^2)");
  bal.finish();
  return b;
}

// [bushing.friction]: a bearing block's casing friction (docs/model.md §11,
// seed Eqs. 3.41-3.42).
FrictionSpec read_friction(const TomlReader& fr, const BushingSpec& s) {
  if (s.type != BushingType::BearingBlock)
    fr.fail("coefficient", "[bushing.friction] is only valid for type = \"bearing_block\" (a pressure plate does not slide in the casing)");
  FrictionSpec f;
  f.coefficient = fr.number("coefficient", Range::closed(0, 1), "casing friction coefficient mu_f");
  f.breakaway_velocity_m_per_s =
      fr.number("breakaway_velocity_mm_per_s", Range::open_closed(0, 1e3), "breakaway velocity v_brk in mm/s") * kMm;
  f.viscous_n_s_per_m = fr.number_or("viscous_n_s_per_m", 0.0, Range::non_negative(), "viscous friction coefficient f in N s/m");
  double xmin = 1e300, xmax = -1e300;
  for (Vec2 v : s.outline_m.pts) { xmin = std::min(xmin, v.x); xmax = std::max(xmax, v.x); }
  const double flank_mm2 = s.thickness_m * (xmax - xmin) / (kMm * kMm);
  f.radial_area_m2 = fr.number_or("radial_area_mm2", flank_mm2, Range::positive(),
                                  "radial LP area Area_LP in mm^2 (default: thickness x outline extent along x)") * kMm * kMm;
  f.journal_load_drive_n_per_pa =
      fr.number_or("journal_load_drive_n_per_bar", 0.0, Range::non_negative(), "drive-gear journal load on the block, N per bar of delivery - suction") / kBar;
  f.journal_load_driven_n_per_pa =
      fr.number_or("journal_load_driven_n_per_bar", 0.0, Range::non_negative(), "driven-gear journal load on the block, N per bar of delivery - suction") / kBar;
  fr.finish();
  return f;
}

// [bushing]: type, outline, thickness, support, roughness, then its
// materials, grooves, balance and (bearing blocks) casing friction.
void read_bushing(const TomlReader& b, const GearPair& pair, BushingSpec& s) {
  s.type = b.choice_of("type", kBushingTypes);
  s.outline_m = read_outline(b, pair);
  s.thickness_m = b.number("thickness_mm", Range::open_closed(0, 500), "bushing thickness in mm") * kMm;
  s.constraint = b.choice_or("constraint", "lp_side", {"lp_side", "back_face"});
  s.roughness_rq_m = b.number("roughness_rq_um", Range::closed(0, 20), "RMS roughness of the bushing face in um") * kUm;
  s.materials = read_bushing_materials(b);
  for (const TomlReader& gr : b.tables("grooves")) s.grooves.push_back(read_groove(gr, s.outline_m));
  if (auto bal = b.table_opt("balance")) s.balance = read_balance(*bal, s.outline_m, pair);
  if (auto fr = b.table_opt("friction")) s.friction = read_friction(*fr, s);
  b.finish();
}

// [fluid]: the fluid (docs/model.md §3) and its cavitation pressure.
void read_fluid(const TomlReader& f, Fluid& fluid) {
  fluid.kind = f.choice_of("name", kFluids);
  fluid.cavitation_pressure_pa =
      f.number("cavitation_pressure_bar", {0, 5, false, false}, "absolute cavitation pressure in bar") * kBar;
  f.finish();
}

// [shaping]: the gear faces' land and wedge (docs/model.md §1), on which gears.
void read_shaping(const TomlReader& sh, Shaping& s) {
  s.step_fraction = sh.number_or("step_fraction", 0.0, {0, 1, false, true}, "land fraction of the tooth width");
  s.wedge_depth_m = sh.number_or("wedge_depth_um", 0.0, Range::closed(0, 25),
                                 "wedge depth in um (deeper than 25 um exceeds any lateral gap)") * kUm;
  const std::string on = sh.choice_or("gears", "both", {"both", "drive", "driven"});
  s.on_drive = on != "driven";
  s.on_driven = on != "drive";
  sh.finish();
}

// [tooth_space_pressure]: the ramp model's angles or a table (docs/model.md §6).
void read_tooth_space_pressure(const TomlReader& t, const std::string& design_path, ToothSpacePressureModel& m) {
  m.kind = t.choice_or_of("model", ToothSpacePressureModel::Kind::Ramp, ToothSpacePressureModel::kKinds);
  m.mesh_half_angle_rad = t.number_or("mesh_half_angle_deg", 25.0, Range::open_closed(0, 90),
                                      "half-width of the meshing zone about the line of centres, deg") * kDeg;
  m.seal_start_rad = t.number_or("seal_start_deg", 60.0, Range::open_closed(0, 360), "travel angle where the sealing arc starts, deg") * kDeg;
  m.seal_end_rad = t.number_or("seal_end_deg", 300.0, Range::open_closed(0, 360), "travel angle where the delivery arc starts, deg") * kDeg;
  if (m.seal_end_rad <= m.seal_start_rad) t.fail("seal_end_deg", "expected seal_end_deg > seal_start_deg");
  if (m.kind == ToothSpacePressureModel::Kind::Table) read_tsv_table(t, m, design_path);
  t.finish();
}

// [contact]: the asperity contact model (docs/model.md §8), its parameters or table.
void read_contact(const TomlReader& c, const std::string& design_path, ContactSpec& s) {
  s.model = c.choice_or("model", "greenwood_tripp", {"greenwood_tripp", "elastic_plastic", "table"});
  s.eta_beta_sigma = c.number_or("eta_beta_sigma", 0.04, Range::open_closed(0, 1), "asperity density x radius x sigma (typ. 0.03-0.05)");
  s.sigma_over_beta = c.number_or("sigma_over_beta", 0.01, Range::open_closed(0, 1), "sigma / asperity radius (typ. 1e-3 to 1e-2)");
  s.friction_coefficient = c.number_or("friction_coefficient", 0.1, Range::closed(0, 1), "asperity friction coefficient mu_f");
  if (s.model == "table") {
    std::filesystem::path tp(c.string("table_csv", "CSV file h_over_sigma,p_over_Estar,area_fraction"));
    if (tp.is_relative()) tp = std::filesystem::path(design_path).parent_path() / tp;
    s.table_path = tp.string();
    s.table = parse_contact_table(read_text_file(s.table_path, "contact table (contact.table_csv)"), s.table_path);
  }
  c.finish();
}

}  // namespace

Polygon twin_circle_outline(double d, double rb, int n) {
  Polygon p;
  const double a0 = std::acos(std::min(1.0, 0.5 * d / rb));
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (2 * kPi - 2 * a0) * i / n;
    p.pts.push_back({rb * std::cos(a), rb * std::sin(a)});
  }
  for (int i = 1; i < n; ++i) {
    const double a = -(kPi - a0) + (2 * kPi - 2 * a0) * i / n;
    p.pts.push_back({d + rb * std::cos(a), rb * std::sin(a)});
  }
  return p;
}

void require_balance(const Design& design) {
  if (design.bushing.balance.hp_area_m2 > 0) return;
  throw InputError(design.source_path + ": bushing.balance: missing; a balanced bushing needs its balance areas ("
                   "`egmopt geometry " + design.source_path + "` prints a nominal [bushing.balance] for this design)");
}

Design load_design(const std::string& path) {
  return load_design_text(read_text_file(path, "design file"), path);
}

// The sections in the order their checks depend on (the bushing's outline
// on the gears) and the messages' order: machine, gears, bushing, fluid,
// shaping, tooth-space pressure, contact; then the cross-checks.
Design load_design_text(std::string_view toml_text, const std::string& path) {
  const toml::table root = parse_toml_text(toml_text, path);
  const TomlReader r(root, path, "");
  Design d;
  d.source_path = path;
  read_machine(r.table("machine"), d);
  read_gears(r.table("gears"), d.gears);
  const GearPair pair(d.gears);
  read_bushing(r.table("bushing"), pair, d.bushing);
  read_fluid(r.table("fluid"), d.fluid);
  if (auto sh = r.table_opt("shaping")) read_shaping(*sh, d.shaping);
  read_tooth_space_pressure(r.table("tooth_space_pressure"), path, d.tooth_space_pressure);
  if (auto c = r.table_opt("contact")) read_contact(*c, path, d.contact);
  r.finish();
  validate_design(d);
  return d;
}

void validate_design(const Design& d) {
  const std::string& f = d.source_path;
  const GearPair pair(d.gears);
  const Gear& g = pair.gear();
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw InputError(f + ": " + key + ": " + msg);
  };
  std::ostringstream os;
  if (g.half_thickness_angle(g.tip_radius()) <= 0)
    fail("gears.profile_shift", "the teeth come to a point below the tip circle; lower the addendum or the shift");
  if (g.bore_radius() >= g.root_radius()) {
    os << "expected a bore radius below the root radius " << g.root_radius() / kMm << " mm";
    fail("gears.bore_radius_mm", os.str());
  }
  const double dist = pair.centre_distance();
  if (dist <= 2 * g.root_radius() || dist >= 2 * g.tip_radius()) {
    os << "centre distance " << dist / kMm << " mm expected between 2 r_f = " << 2 * g.root_radius() / kMm
       << " and 2 R = " << 2 * g.tip_radius() / kMm << " mm";
    fail("gears.centre_distance_mm", os.str());
  }
  if (pair.contact_ratio() < 1.0) {
    os << "contact ratio " << pair.contact_ratio() << " < 1: the pair cannot mesh continuously";
    fail("gears", os.str());
  }
}

}  // namespace egm
