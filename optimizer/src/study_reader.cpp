// The optimization study file (format in studies/README.md): one reader per
// table, each checking its keys as it reads them (the first failing check is
// the error reported).
#include <cstdio>
#include <filesystem>

#include "egm/design_io.hpp"
#include "egm/film.hpp"
#include "egm/gap.hpp"
#include "egm/input_error.hpp"
#include "egm/text_input.hpp"
#include "egm/toml_reader.hpp"
#include "egmopt/study.hpp"
#include "film_models.hpp"
#include "refine_option.hpp"
#include "study_paths.hpp"

namespace egmopt {

namespace {

// [study]: the name, the base design and the output folder (relative to the
// study file's folder), the random seed.
void read_study_table(const egm::TomlReader& r, const std::filesystem::path& base, OptimizationStudy& s) {
  const egm::TomlReader t = r.table("study");
  const StudyPaths paths = read_study_paths(t, base);
  if (t.has("kind")) t.choice("kind", {"optimize"});
  s.name = paths.name;
  s.design_path = paths.design;
  s.out_dir = paths.out_dir;
  s.algorithm.seed = static_cast<std::uint64_t>(t.integer_or("seed", 1, 0, 2147483647, "random seed"));
  t.finish();
}

// The i-th [[operating_conditions]] table; its name differs from the earlier
// ones' and from the aggregates' words.
NamedCondition read_condition(const egm::TomlReader& t, std::size_t i, const std::vector<NamedCondition>& earlier) {
  NamedCondition c;
  c.name = t.string_or("name", "op" + std::to_string(i + 1), "name of the operating condition");
  for (const auto& o : earlier)
    if (o.name == c.name) t.fail("name", "expected a unique name, \"" + c.name + "\" is used twice");
  if (egm::from_name(Aggregate::kKinds, c.name))
    t.fail("name", "\"" + c.name + "\" is reserved (an aggregate), choose another name");
  const double p = t.number("pressure_bar", egm::Range::closed(0, 2000), "delivery pressure, bar gauge");
  const double n = t.number("speed_rpm", egm::Range::open_closed(0, 1e5), "shaft speed, rpm");
  const double pin = t.number_or("inlet_bar", 0.0, egm::Range::closed(-1, 2000), "inlet pressure, bar gauge");
  const double pc = t.number_or("case_bar", 0.0, egm::Range::closed(-1, 2000), "case pressure, bar gauge");
  const double tc = t.number_or("temperature_c", 50.0, {-60, 300, true, true}, "fluid temperature, C");
  if (p < pin) t.fail("pressure_bar", "expected a delivery pressure >= inlet_bar (pump mode)");
  c.op.outlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * p;
  c.op.speed_rad_per_s = egm::kPi / 30 * n;
  c.op.inlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * pin;
  c.op.case_pressure_pa = egm::kAtmosphere_Pa + 1e5 * pc;
  c.op.temperature_k = 273.15 + tc;
  char b[160];
  std::snprintf(b, sizeof b, "p=%.9g;n=%.9g;in=%.9g;case=%.9g;T=%.9g", p, n, pin, pc, tc);
  c.spec = b;
  t.finish();
  return c;
}

std::vector<NamedCondition> read_conditions(const egm::TomlReader& r) {
  const std::vector<egm::TomlReader> tables = r.tables("operating_conditions");
  if (tables.empty()) r.fail("operating_conditions", "expected at least one [[operating_conditions]] table");
  std::vector<NamedCondition> conditions;
  for (std::size_t i = 0; i < tables.size(); ++i) conditions.push_back(read_condition(tables[i], i, conditions));
  return conditions;
}

// One [[variables]] table: a variable kind (design_space.hpp) named once, its
// bounds within the kind's range.
Variable read_variable(const egm::TomlReader& t, const std::vector<std::string>& names, const std::vector<Variable>& earlier) {
  Variable v;
  v.name = t.choice("name", names);
  const VariableKind* kind = nullptr;
  for (const auto& k : variable_kinds())
    if (k.name == v.name) kind = &k;
  v.lower = t.number("lower", egm::Range::closed(kind->lo, kind->hi), kind->meaning + ", lower bound in " + kind->unit);
  v.upper = t.number("upper", egm::Range::closed(kind->lo, kind->hi), kind->meaning + ", upper bound in " + kind->unit);
  if (!(v.upper > v.lower)) t.fail("upper", "expected upper > lower");
  for (const auto& o : earlier)
    if (o.name == v.name) t.fail("name", "expected each variable once, \"" + v.name + "\" is given twice");
  t.finish();
  return v;
}

std::vector<Variable> read_variables(const egm::TomlReader& r) {
  const std::vector<egm::TomlReader> tables = r.tables("variables");
  if (tables.empty()) r.fail("variables", "expected at least one [[variables]] table");
  std::vector<std::string> names;
  for (const auto& k : variable_kinds()) names.push_back(k.name);
  std::vector<Variable> variables;
  for (const auto& t : tables) variables.push_back(read_variable(t, names, variables));
  return variables;
}

// "aggregate": a word of Aggregate::kKinds or a condition's name.
Aggregate read_aggregate(const egm::TomlReader& t, const std::vector<NamedCondition>& conds, const char* fallback) {
  Aggregate a;
  std::vector<std::string> valid = egm::names(Aggregate::kKinds);
  for (const auto& c : conds) valid.push_back(c.name);
  const std::string s = t.choice_or("aggregate", fallback, valid);
  a.text = s;
  if (const auto kind = egm::from_name(Aggregate::kKinds, s)) {
    a.kind = *kind;
  } else {
    a.kind = Aggregate::Kind::Condition;
    for (std::size_t i = 0; i < conds.size(); ++i)
      if (conds[i].name == s) a.condition = i;
  }
  return a;
}

// A table's metric: one of metric_names(), or a renamed one's old name (read
// as the new, with a notice).
std::string read_metric(const egm::TomlReader& t, std::vector<std::string>& notices) {
  if (t.has("metric")) {
    const std::string name = t.string("metric", "a metric name");
    const auto renamed = renamed_metrics().find(name);
    if (renamed != renamed_metrics().end()) {
      notices.push_back(t.where("metric") + ": \"" + name + "\" is now \"" + renamed->second +
                        "\" (read as that; the old name will go)");
      return renamed->second;
    }
  }
  return t.choice("metric", metric_names());
}

std::vector<ObjectiveSpec> read_objectives(const egm::TomlReader& r, const std::vector<NamedCondition>& conds,
                                           std::vector<std::string>& notices) {
  const std::vector<egm::TomlReader> tables = r.tables("objectives");
  if (tables.empty()) r.fail("objectives", "expected at least one [[objectives]] table");
  std::vector<ObjectiveSpec> objectives;
  for (const auto& t : tables) {
    ObjectiveSpec o;
    o.metric = read_metric(t, notices);
    o.aggregate = read_aggregate(t, conds, "sum");
    t.finish();
    objectives.push_back(o);
  }
  return objectives;
}

// One [[constraints]] table: a metric's aggregate with a min and/or a max.
ConstraintSpec read_constraint(const egm::TomlReader& t, const std::vector<NamedCondition>& conds,
                               std::vector<std::string>& notices) {
  ConstraintSpec c;
  c.metric = read_metric(t, notices);
  c.aggregate = read_aggregate(t, conds, "min");
  c.has_min = t.has("min");
  c.has_max = t.has("max");
  if (c.has_min) c.min = t.number("min", {}, "lower limit of the metric");
  if (c.has_max) c.max = t.number("max", {}, "upper limit of the metric");
  if (!c.has_min && !c.has_max) t.fail("metric", "expected a min and/or a max for the constraint");
  if (c.has_min && c.has_max && !(c.max > c.min)) t.fail("max", "expected max > min");
  t.finish();
  return c;
}

std::vector<ConstraintSpec> read_constraints(const egm::TomlReader& r, const std::vector<NamedCondition>& conds,
                                             std::vector<std::string>& notices) {
  std::vector<ConstraintSpec> constraints;
  for (const auto& t : r.tables("constraints")) constraints.push_back(read_constraint(t, conds, notices));
  return constraints;
}

// [algorithm] keys of each algorithm (max_iterations, shared by nlopt and
// ipopt, is read on its own).
DmsSettings read_dms_settings(const egm::TomlReader& t) {
  DmsSettings dms;
  dms.initial_step = t.number_or("initial_step", dms.initial_step, egm::Range::open_closed(0, 1), "dms: initial poll step, normalised");
  dms.min_step = t.number_or("min_step", dms.min_step, egm::Range::open_closed(0, 1), "dms: smallest poll step, normalised");
  if (!(dms.min_step < dms.initial_step)) t.fail("min_step", "expected min_step < initial_step");
  dms.initial_points = t.integer_or("initial_points", dms.initial_points, 0, 1000, "dms: Latin-hypercube starting points (0 = 2n)");
  dms.poll_centres = t.integer_or("poll_centres", dms.poll_centres, 1, 64, "dms: centres polled per iteration");
  return dms;
}

NloptSettings read_nlopt_settings(const egm::TomlReader& t) {
  NloptSettings nlopt;
  nlopt.scalarization = t.choice_or("scalarization", nlopt.scalarization, egm::names(kScalarizations));
  nlopt.local_method = t.choice_or("local_method", nlopt.local_method, egm::names(kLocalMethods));
  nlopt.weights = t.integer_or("weights", nlopt.weights, 1, 1000, "nlopt: number of weight vectors");
  return nlopt;
}

IpoptSettings read_ipopt_settings(const egm::TomlReader& t) {
  IpoptSettings ipopt;
  ipopt.epsilon_levels = t.integer_or("epsilon_levels", ipopt.epsilon_levels, 1, 1000, "ipopt: epsilon levels");
  ipopt.fd_step = t.number_or("fd_step", ipopt.fd_step, {0, 0.5, true, false}, "ipopt: finite-difference step, normalised");
  return ipopt;
}

// [algorithm]: the algorithm's name, the budget, the hypervolume reference and
// the settings. Every algorithm's keys are checked whichever algorithm the
// study names (a study may keep another one's settings); the named one's are
// kept.
void read_algorithm_table(const egm::TomlReader& r, OptimizationStudy& s) {
  const egm::TomlReader t = r.table("algorithm");
  AlgorithmSettings& a = s.algorithm;
  a.name = t.choice("name", egm::names(kAlgorithms));
  s.max_evaluations = static_cast<std::size_t>(t.integer("max_evaluations", 1, 100000, "budget: distinct designs evaluated"));
  if (t.has("hypervolume_reference")) {
    s.hypervolume_reference = t.numbers("hypervolume_reference", "reference point, one value per objective");
    if (s.hypervolume_reference.size() != s.objectives.size())
      t.fail("hypervolume_reference", "expected " + std::to_string(s.objectives.size()) + " values (one per objective), got " +
                                           std::to_string(s.hypervolume_reference.size()));
  }
  const DmsSettings dms = read_dms_settings(t);
  NloptSettings nlopt = read_nlopt_settings(t);
  IpoptSettings ipopt = read_ipopt_settings(t);
  nlopt.max_iterations = ipopt.max_iterations =
      t.integer_or("max_iterations", nlopt.max_iterations, 1, 100000, "iterations per sub-problem");
  switch (*egm::from_name(kAlgorithms, a.name)) {
    case AlgorithmKind::Dms: a.dms = dms; break;
    case AlgorithmKind::Nlopt: a.nlopt = nlopt; break;
    case AlgorithmKind::Ipopt: a.ipopt = ipopt; break;
  }
  t.finish();
}

// [model]: the settings of every evaluation of the study.
StudyModel read_model_table(const egm::TomlReader& t) {
  StudyModel m;
  m.mixed = t.choice_or_of("film", FilmModel::Mixed, kFilmModels) == FilmModel::Mixed;
  m.cavitation = t.choice_or("cavitation", m.cavitation, egm::names(egm::kCavitationModels));
  m.refine = t.integer_or("refine", m.refine, 0, kMaxFullEvaluationRefine, "grid refinement level");
  m.steps_per_period = t.integer_or("steps_per_period", m.steps_per_period, 1, 1024, "march steps per tooth pitch");
  const int cells_per_pitch = egm::GridOptions{}.cells_per_pitch << m.refine;
  if (cells_per_pitch % m.steps_per_period != 0)
    t.fail("steps_per_period", "expected a divisor of " + std::to_string(cells_per_pitch) + " (cells per pitch)");
  m.max_periods = t.integer_or("max_periods", m.max_periods, 1, 1000, "period-map iterations");
  m.accept_not_periodic = t.boolean_or("accept_not_periodic", m.accept_not_periodic);
  m.thermal = t.boolean_or("thermal", m.thermal);
  t.finish();
  return m;
}

// The base design must exist and be valid, and the variables fit it.
void check_base_design(const OptimizationStudy& s) {
  egm::Design base_design;
  try {
    base_design = egm::load_design(s.design_path);
    egm::require_balance(base_design);
  } catch (const egm::InputError& e) {
    throw egm::InputError(s.path + ": study.design: " + e.what());
  }
  try {
    DesignSpace space(base_design, s.variables);
  } catch (const std::invalid_argument& e) {
    throw egm::InputError(s.path + ": variables: " + e.what());
  }
}

}  // namespace

OptimizationStudy read_optimization_study(const std::string& path) {
  return read_optimization_study_text(egm::read_text_file(path, "study file"), path);
}

OptimizationStudy read_optimization_study_text(const std::string& text, const std::string& path) {
  const toml::table root = egm::parse_toml_text(text, path);
  const egm::TomlReader r(root, path, "");
  OptimizationStudy s;
  s.path = path;
  read_study_table(r, std::filesystem::path(path).parent_path(), s);
  s.conditions = read_conditions(r);
  s.variables = read_variables(r);
  s.objectives = read_objectives(r, s.conditions, s.notices);
  s.constraints = read_constraints(r, s.conditions, s.notices);
  read_algorithm_table(r, s);
  if (auto t = r.table_opt("model")) s.model = read_model_table(*t);
  r.finish();
  check_base_design(s);
  return s;
}

}  // namespace egmopt
