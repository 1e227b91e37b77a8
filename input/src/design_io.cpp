#include "egm/design_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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

Design load_design(const std::string& path) {
  return load_design_text(read_text_file(path, "design file"), path);
}

Design load_design_text(std::string_view toml_text, const std::string& path) {
  const toml::table root = parse_toml_text(toml_text, path);
  const TomlReader r(root, path, "");
  Design d;
  d.source_path = path;

  {
    const TomlReader m = r.table("machine");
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
  {
    const TomlReader g = r.table("gears");
    GearSpec& s = d.gears;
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
  const GearPair pair(d.gears);
  {
    const TomlReader b = r.table("bushing");
    BushingSpec& s = d.bushing;
    s.type = b.choice_of("type", kBushingTypes);
    const bool has_r = b.has("outline_radius_mm"), has_p = b.has("outline_mm");
    if (has_r == has_p)
      b.fail(has_p ? "outline_radius_mm" : "", "give exactly one of outline_radius_mm (twin circle) or outline_mm (polygon)");
    if (has_r) {
      const double rb = b.number("outline_radius_mm", Range::positive(), "radius of the twin-circle outline in mm") * kMm;
      if (rb < pair.gear().tip_radius())
        b.fail("outline_radius_mm", "expected at least the tip radius " +
                                        std::to_string(pair.gear().tip_radius() / kMm) + " mm");
      s.outline_m = twin_circle_outline(pair.centre_distance(), rb);
    } else {
      for (Vec2 v : b.points("outline_mm", "bushing face outline in mm")) s.outline_m.pts.push_back(v * kMm);
      if (s.outline_m.pts.size() < 3) b.fail("outline_mm", "expected at least 3 points");
    }
    s.thickness_m = b.number("thickness_mm", Range::open_closed(0, 500), "bushing thickness in mm") * kMm;
    s.constraint = b.choice_or("constraint", "lp_side", {"lp_side", "back_face"});
    s.roughness_rq_m = b.number("roughness_rq_um", Range::closed(0, 20), "RMS roughness of the bushing face in um") * kUm;
    for (const TomlReader& mr : b.tables("materials")) {
      MaterialRegion reg;
      reg.region = mr.choice("region", {"body", "face"});
      reg.thickness_m = mr.number_or("thickness_mm", 0.0, Range::non_negative(), "layer thickness in mm") * kMm;
      reg.material = read_material(mr.table("material"));
      mr.finish();
      s.materials.push_back(reg);
    }
    if (s.materials.empty() || s.materials.front().region != "body")
      b.fail("materials", "expected at least one [[bushing.materials]] entry, the first with region = \"body\"");
    for (const TomlReader& gr : b.tables("grooves")) {
      Groove g;
      g.name = gr.string_or("name", "groove", "groove name");
      g.kind = gr.choice_of("kind", kGrooveKinds);
      for (Vec2 v : gr.points("polygon_mm", "groove outline in mm, bushing frame")) g.polygon_m.pts.push_back(v * kMm);
      if (g.polygon_m.pts.size() < 3) gr.fail("polygon_mm", "expected at least 3 points");
      for (Vec2 v : g.polygon_m.pts)
        if (!s.outline_m.contains(v)) {
          std::ostringstream os;
          os << "vertex (" << v.x / kMm << ", " << v.y / kMm << ") mm lies outside the bushing outline";
          gr.fail("polygon_mm", os.str());
        }
      gr.finish();
      s.grooves.push_back(g);
    }
    const TomlReader bal = b.table("balance");
    s.balance.hp_area_m2 = bal.number("hp_area_mm2", Range::positive(), "HP balance area A in mm^2") * kMm * kMm;
    s.balance.hp_point_m = bal.pair("hp_force_point_mm", "point (X, Y) of the HP balance force in mm") * kMm;
    s.balance.lp_area_m2 = bal.number("lp_area_mm2", Range::non_negative(), "LP balance area in mm^2") * kMm * kMm;
    s.balance.lp_point_m = bal.pair("lp_centroid_mm", "centroid of the LP balance area in mm") * kMm;
    s.balance.lp_pressure_fraction =
        bal.number_or("lp_pressure_percent", 0.0, Range::closed(0, 100),
                      "pressure on the LP area, percent of the way from inlet to outlet pressure") / 100;
    for (auto [key, pt] : {std::pair{"hp_force_point_mm", s.balance.hp_point_m},
                           std::pair{"lp_centroid_mm", s.balance.lp_point_m}})
      if (!s.outline_m.contains(pt)) bal.fail(key, "expected a point inside the bushing outline");
    const double face_area = s.outline_m.area();
    if (s.balance.hp_area_m2 + s.balance.lp_area_m2 > face_area)
      bal.fail("hp_area_mm2", "HP + LP balance areas exceed the bushing's back face (" +
                                  std::to_string(face_area / (kMm * kMm)) + " mm^2)");
    bal.finish();
    if (auto fr = b.table_opt("friction")) {  // casing friction (docs/model.md §11, seed Eqs. 3.41-3.42)
      if (s.type != BushingType::BearingBlock)
        fr->fail("coefficient", "[bushing.friction] is only valid for type = \"bearing_block\" (a pressure plate does not slide in the casing)");
      FrictionSpec f;
      f.coefficient = fr->number("coefficient", Range::closed(0, 1), "casing friction coefficient mu_f");
      f.breakaway_velocity_m_per_s =
          fr->number("breakaway_velocity_mm_per_s", Range::open_closed(0, 1e3), "breakaway velocity v_brk in mm/s") * kMm;
      f.viscous_n_s_per_m = fr->number_or("viscous_n_s_per_m", 0.0, Range::non_negative(), "viscous friction coefficient f in N s/m");
      double xmin = 1e300, xmax = -1e300;
      for (Vec2 v : s.outline_m.pts) { xmin = std::min(xmin, v.x); xmax = std::max(xmax, v.x); }
      const double flank_mm2 = s.thickness_m * (xmax - xmin) / (kMm * kMm);
      f.radial_area_m2 = fr->number_or("radial_area_mm2", flank_mm2, Range::positive(),
                                       "radial LP area Area_LP in mm^2 (default: thickness x outline extent along x)") * kMm * kMm;
      f.journal_load_drive_n_per_pa =
          fr->number_or("journal_load_drive_n_per_bar", 0.0, Range::non_negative(), "drive-gear journal load on the block, N per bar of delivery - suction") / kBar;
      f.journal_load_driven_n_per_pa =
          fr->number_or("journal_load_driven_n_per_bar", 0.0, Range::non_negative(), "driven-gear journal load on the block, N per bar of delivery - suction") / kBar;
      fr->finish();
      s.friction = f;
    }
    b.finish();
  }
  {
    const TomlReader f = r.table("fluid");
    d.fluid.kind = f.choice_of("name", kFluids);
    d.fluid.cavitation_pressure_pa =
        f.number("cavitation_pressure_bar", {0, 5, false, false}, "absolute cavitation pressure in bar") * kBar;
    f.finish();
  }
  if (auto sh = r.table_opt("shaping")) {
    d.shaping.step_fraction = sh->number_or("step_fraction", 0.0, {0, 1, false, true}, "land fraction of the tooth width");
    d.shaping.wedge_depth_m = sh->number_or("wedge_depth_um", 0.0, Range::closed(0, 25),
                                            "wedge depth in um (deeper than 25 um exceeds any lateral gap)") * kUm;
    const std::string on = sh->choice_or("gears", "both", {"both", "drive", "driven"});
    d.shaping.on_drive = on != "driven";
    d.shaping.on_driven = on != "drive";
    sh->finish();
  }
  {
    const TomlReader t = r.table("tooth_space_pressure");
    ToothSpacePressureModel& m = d.tooth_space_pressure;
    m.kind = t.choice_or_of("model", ToothSpacePressureModel::Kind::Ramp, ToothSpacePressureModel::kKinds);
    m.mesh_half_angle_rad = t.number_or("mesh_half_angle_deg", 25.0, Range::open_closed(0, 90),
                                        "half-width of the meshing zone about the line of centres, deg") * kDeg;
    m.seal_start_rad = t.number_or("seal_start_deg", 60.0, Range::open_closed(0, 360), "travel angle where the sealing arc starts, deg") * kDeg;
    m.seal_end_rad = t.number_or("seal_end_deg", 300.0, Range::open_closed(0, 360), "travel angle where the delivery arc starts, deg") * kDeg;
    if (m.seal_end_rad <= m.seal_start_rad) t.fail("seal_end_deg", "expected seal_end_deg > seal_start_deg");
    if (m.kind == ToothSpacePressureModel::Kind::Table) read_tsv_table(t, m, path);
    t.finish();
  }
  if (auto c = r.table_opt("contact")) {
    d.contact.model = c->choice_or("model", "greenwood_tripp", {"greenwood_tripp", "elastic_plastic", "table"});
    d.contact.eta_beta_sigma = c->number_or("eta_beta_sigma", 0.04, Range::open_closed(0, 1), "asperity density x radius x sigma (typ. 0.03-0.05)");
    d.contact.sigma_over_beta = c->number_or("sigma_over_beta", 0.01, Range::open_closed(0, 1), "sigma / asperity radius (typ. 1e-3 to 1e-2)");
    d.contact.friction_coefficient = c->number_or("friction_coefficient", 0.1, Range::closed(0, 1), "asperity friction coefficient mu_f");
    if (d.contact.model == "table") {
      std::filesystem::path tp(c->string("table_csv", "CSV file h_over_sigma,p_over_Estar,area_fraction"));
      if (tp.is_relative()) tp = std::filesystem::path(path).parent_path() / tp;
      d.contact.table_path = tp.string();
      d.contact.table = parse_contact_table(read_text_file(d.contact.table_path, "contact table (contact.table_csv)"),
                                            d.contact.table_path);
    }
    c->finish();
  }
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
