// The sweep study file (format in studies/README.md): the [study] table names
// the kind, which says the other tables; one reader per table, each checking
// its keys as it reads them (the first failing check is the error reported).
#include <filesystem>

#include "egm/film.hpp"
#include "egm/text_input.hpp"
#include "egm/toml_reader.hpp"
#include "egmopt/sweep.hpp"
#include "film_models.hpp"
#include "study_paths.hpp"

namespace egmopt {

namespace {

// [study]: the name, the kind, the design and the output folder (relative to
// the study file's folder).
void read_study_table(const egm::TomlReader& r, const std::filesystem::path& base, SweepStudy& s) {
  const egm::TomlReader t = r.table("study");
  const StudyPaths paths = read_study_paths(t, base);
  s.kind = t.choice("kind", egm::names(kSweepKinds));
  s.name = paths.name;
  s.design_path = paths.design;
  s.out_dir = paths.out_dir;
  t.finish();
}

// ------------------------------------------------------------------ sequence
// [operating_condition] of a sequence: what every leg shares.
void read_shared_condition(const egm::TomlReader& t, SweepStudy& s) {
  s.op.case_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("case_bar", 0.0, egm::Range::closed(-1, 2000), "case pressure, bar gauge");
  s.op.temperature_k = 273.15 + t.number_or("temperature_c", 50.0, {-60, 300, true, true}, "fluid temperature, C");
  t.finish();
}

// [model] of a sequence: the film model and the march of each condition.
void read_sequence_model(const egm::TomlReader& t, SweepStudy& s) {
  s.models = {t.choice_or("film", "mixed", egm::names(kFilmModels))};
  s.cavitation = t.choice_or("cavitation", "jfo", egm::names(egm::kCavitationModels));
  s.march = t.choice_or("march", "transient", {"transient", "periodic"});
  s.steps_per_period = t.integer_or("steps_per_period", 16, 2, 1024, "march steps per tooth pitch (divides 32 x 2^refine)");
  s.max_periods = t.integer_or("max_periods", 40, 1, 100000, "periods marched per condition at most");
  s.periodic_tolerance = t.number_or("periodic_tolerance", 2e-3, egm::Range::open_closed(0, 1),
                                     "change of h over a period / mean h that ends a condition");
  s.thermal = t.boolean_or("thermal", false);
  t.finish();
}

// A leg's overrides of the design: the casing friction, the LP-area (nose)
// pressure per condition, the LP balance area.
void read_leg_overrides(const egm::TomlReader& t, SweepStudy::Leg& g) {
  if (t.has("friction_coefficient")) {
    g.friction_coefficient = t.number("friction_coefficient", egm::Range::closed(0, 1), "casing friction coefficient mu_f");
    g.friction_where = t.where("friction_coefficient");
  }
  if (t.has("breakaway_velocity_mm_per_s")) {
    g.breakaway_velocity_m_per_s =
        1e-3 * t.number("breakaway_velocity_mm_per_s", egm::Range::open_closed(0, 1e3), "breakaway velocity v_brk, mm/s");
    g.friction_where = t.where("breakaway_velocity_mm_per_s");
  }
  if (t.has("nose_pressure_percent")) {
    for (double v : t.numbers("nose_pressure_percent", "LP-area pressure per condition, percent from inlet to outlet")) {
      if (!(v >= 0 && v <= 100)) t.fail("nose_pressure_percent", "expected percentages in [0, 100]");
      g.nose_pressure_percent.push_back(v);
    }
    if (g.nose_pressure_percent.size() != 1 && g.nose_pressure_percent.size() != g.outlet_pressures_pa.size())
      t.fail("nose_pressure_percent", "expected one value or one per pressure (" +
                                          std::to_string(g.outlet_pressures_pa.size()) + ")");
  }
  if (t.has("lp_area_mm2")) {
    g.lp_area_m2 = 1e-6 * t.number("lp_area_mm2", egm::Range::non_negative(), "LP balance area of the design, mm^2");
    g.lp_area_where = t.where("lp_area_mm2");
  }
}

// One [[legs]] table, named unlike the earlier legs.
SweepStudy::Leg read_leg(const egm::TomlReader& t, const std::vector<SweepStudy::Leg>& earlier) {
  SweepStudy::Leg g;
  g.name = t.string("name", "leg name");
  for (const SweepStudy::Leg& o : earlier)
    if (o.name == g.name) t.fail("name", "expected a name no other leg has");
  g.speed_rad_per_s = egm::kPi / 30 * t.number("speed_rpm", egm::Range::open_closed(0, 1e5), "shaft speed, rpm");
  g.inlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("inlet_bar", 0.0, egm::Range::closed(-1, 2000), "inlet pressure, bar gauge");
  for (double v : t.numbers("pressures_bar", "outlet pressures in marching order, bar gauge")) {
    if (!(v >= 0 && v <= 2000)) t.fail("pressures_bar", "expected pressures in [0, 2000] bar");
    g.outlet_pressures_pa.push_back(egm::kAtmosphere_Pa + 1e5 * v);
  }
  if (g.outlet_pressures_pa.empty()) t.fail("pressures_bar", "expected at least one pressure");
  g.initial_gap_m = 1e-6 * t.number("initial_gap_um", egm::Range::closed(0.01, 100), "uniform gap of the leg's first condition, um");
  read_leg_overrides(t, g);
  t.finish();
  return g;
}

void read_sequence(const egm::TomlReader& r, SweepStudy& s) {
  if (auto t = r.table_opt("operating_condition")) read_shared_condition(*t, s);
  if (auto t = r.table_opt("sweep")) {
    s.carry_state = t->boolean_or("carry_state", true);
    t->finish();
  }
  if (auto t = r.table_opt("model"))
    read_sequence_model(*t, s);
  else
    s.models = {"mixed"};
  const std::vector<egm::TomlReader> legs = r.tables("legs");
  if (legs.empty()) r.fail("legs", "expected at least one [[legs]] table");
  for (const egm::TomlReader& t : legs) s.legs.push_back(read_leg(t, s.legs));
}

// ------------------------------------------ operating points, load support
// [operating_condition]: the one condition (operating points: the base of the
// swept pressures and speeds).
void read_operating_condition(const egm::TomlReader& r, SweepStudy& s) {
  const egm::TomlReader t = r.table("operating_condition");
  s.op.outlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number("pressure_bar", egm::Range::closed(0, 2000), "delivery pressure, bar gauge");
  s.op.speed_rad_per_s = egm::kPi / 30 * t.number("speed_rpm", egm::Range::open_closed(0, 1e5), "shaft speed, rpm");
  s.op.inlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("inlet_bar", 0.0, egm::Range::closed(-1, 2000), "inlet pressure, bar gauge");
  s.op.case_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("case_bar", 0.0, egm::Range::closed(-1, 2000), "case pressure, bar gauge");
  s.op.temperature_k = 273.15 + t.number_or("temperature_c", 50.0, {-60, 300, true, true}, "fluid temperature, C");
  t.finish();
}

// [sweep] of operating points: pressures x speeds x models.
void read_operating_points_sweep(const egm::TomlReader& t, SweepStudy& s) {
  for (double v : t.numbers("pressures_bar", "delivery pressures, bar gauge")) {
    if (!(v >= 0 && v <= 2000)) t.fail("pressures_bar", "expected pressures in [0, 2000] bar");
    s.pressures_bar.push_back(v);
  }
  for (double v : t.numbers("speeds_rpm", "shaft speeds, rpm")) {
    if (!(v > 0 && v <= 1e5)) t.fail("speeds_rpm", "expected speeds in (0, 1e5] rpm");
    s.speeds_rpm.push_back(v);
  }
  if (s.pressures_bar.empty() || s.speeds_rpm.empty()) t.fail("pressures_bar", "expected at least one pressure and one speed");
  s.models = t.has("models") ? t.strings("models", egm::names(kFilmModels)) : std::vector<std::string>{"mixed"};
  s.cavitation = t.choice_or("cavitation", "jfo", egm::names(egm::kCavitationModels));
  s.deformation = t.boolean_or("deformation", false);
  s.thermal = t.boolean_or("thermal", true);
  s.max_periods = t.integer_or("max_periods", egm::ModelOptions{}.max_periods, 1, 100000,
                               "period-map iterations per condition at most");
  t.finish();
}

// [sweep] of load support: log-spaced uniform gaps x roughnesses.
void read_load_support_sweep(const egm::TomlReader& t, SweepStudy& s) {
  // 1e-4 .. 1e3 um: any lateral gap; a denormal or huge value made the log-spaced gaps 0 or inf
  s.gap_min_m = 1e-6 * t.number("gap_um_min", egm::Range::closed(1e-4, 1e3), "smallest uniform gap, um");
  s.gap_max_m = 1e-6 * t.number("gap_um_max", egm::Range::closed(1e-4, 1e3), "largest uniform gap, um");
  if (s.gap_max_m <= s.gap_min_m) t.fail("gap_um_max", "expected gap_um_max > gap_um_min");
  s.points = t.integer("points", 2, 1000, "number of gaps (log-spaced)");
  for (double v : t.numbers("roughness_rq_um", "composite RMS roughnesses, um")) {
    if (!(v > 0) || v > 20) t.fail("roughness_rq_um", "expected roughnesses in (0, 20] um");
    s.rq_m.push_back(v * 1e-6);
  }
  if (s.rq_m.empty()) t.fail("roughness_rq_um", "expected at least one roughness");
  s.angle_rad = egm::kPi / 180 * t.number_or("shaft_angle_deg", 0.0, egm::Range::closed(-360, 360), "shaft angle, deg");
  t.finish();
}

}  // namespace

SweepStudy read_sweep_study(const std::string& path) {
  return read_sweep_study_text(egm::read_text_file(path, "study file"), path);
}

SweepStudy read_sweep_study_text(std::string_view toml_text, const std::string& path) {
  const toml::table root = egm::parse_toml_text(toml_text, path);
  const egm::TomlReader r(root, path, "");
  SweepStudy s;
  read_study_table(r, std::filesystem::path(path).parent_path(), s);
  switch (*egm::from_name(kSweepKinds, s.kind)) {
    case SweepKind::Sequence:
      read_sequence(r, s);
      break;
    case SweepKind::OperatingPoints:
      read_operating_condition(r, s);
      read_operating_points_sweep(r.table("sweep"), s);
      break;
    case SweepKind::LoadSupport:
      read_operating_condition(r, s);
      read_load_support_sweep(r.table("sweep"), s);
      break;
  }
  r.finish();
  return s;
}

}  // namespace egmopt
