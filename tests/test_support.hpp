#pragma once
// Small helpers shared by the tests: the source tree, an empty scratch
// folder under the build tree, and design files with one textual change.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/gear.hpp"
#include "egm/input_error.hpp"

namespace egm_test {

// A Case 2 condition of the seed's Ch. 7 (docs/reference_cases.md): 0.3 p_ref at
// 0.78 n_ref, inlet 0.05 p_ref (p_ref 207 bar, n_ref 10000 rpm).
inline egm::OperatingCondition case2_op() {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + 62.1e5;
  op.inlet_pressure_pa = egm::kAtmosphere_Pa + 10.35e5;
  op.speed_rad_per_s = 7800 * egm::kPi / 30;
  return op;
}

inline const std::string kSrc = EGM_SOURCE_DIR;
inline const std::string kEgmopt = std::string(EGM_BINARY_DIR) + "/egmopt";

// Runs a shell command; its exit code (-1 if it did not exit normally).
inline int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// `egmopt evaluate DESIGN` at Case 1B's 100 bar, 1000 rpm on a quick model
// (isothermal, no cavitation model, 8 steps per pitch: ~0.5 s) plus `extra`,
// into dir/name (its output in dir/name.txt); the exit code.
inline int quick_evaluate(const std::filesystem::path& dir, const std::string& name, const std::string& extra,
                          const std::string& design) {
  return sh(kEgmopt + " evaluate " + design + " --op pressure_bar=100,speed_rpm=1000 --isothermal --cavitation none " +
            "--steps-per-period 8 --quiet --out " + (dir / name).string() + " " + extra + " > " +
            (dir / (name + ".txt")).string() + " 2>&1");
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// build/test_out/<name>, emptied.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(EGM_BINARY_DIR) / "test_out" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// designs/<base>.toml with the first `from` replaced by `to`, written to
// <temp>/<folder>/<name>.toml; returns that path (a missing `from` fails the test).
inline std::string design_variant(const std::string& base, const std::string& folder, const std::string& name,
                                  const std::string& from, const std::string& to) {
  std::string text = read_text(kSrc + "/designs/" + base + ".toml");
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test setup: '" << from << "' not in " << base << ".toml";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".toml")).string();
  std::ofstream(path) << text;
  return path;
}

// Line number of the first line containing `needle` in the file (1-based), or -1.
inline int line_of(const std::string& path, const std::string& needle) {
  std::ifstream in(path);
  std::string l;
  for (int n = 1; std::getline(in, l); ++n)
    if (l.find(needle) != std::string::npos) return n;
  return -1;
}

// The InputError message of loading the design, or "" if it loads.
inline std::string design_error(const std::string& path) {
  try {
    egm::load_design(path);
  } catch (const egm::InputError& e) {
    return e.what();
  }
  return "";
}

// Lines of a JSON-lines log (a line cut by a kill does not count); their
// "key"s into *keys.
inline std::size_t log_lines(const std::filesystem::path& p, std::set<std::string>* keys = nullptr) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    try {
      const auto j = nlohmann::json::parse(line);
      if (keys) keys->insert(j.at("key").get<std::string>());
      ++n;
    } catch (const std::exception&) {
    }
  }
  return n;
}

// Starts `cmd` (through /bin/sh, exec'd: the pid is the command's own).
inline pid_t spawn(const std::string& cmd) {
  const std::string c = "exec " + cmd;
  std::vector<char*> argv{const_cast<char*>("sh"), const_cast<char*>("-c"), const_cast<char*>(c.c_str()), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

// Two copies of a study (their output folders "whole" and "cut" beside them
// in dir): "whole" runs to its budget; "cut" is killed (SIGKILL) once its
// log holds kill_after evaluations -- inside the study: it must not have
// finished -- and resumed. Nothing may run twice, and the fronts must agree.
inline void expect_killed_study_resumes(const std::filesystem::path& dir, const std::string& whole,
                                        const std::string& cut, std::size_t budget, std::size_t kill_after) {
  namespace fs = std::filesystem;
  const std::string b = " --quiet --max-evaluations " + std::to_string(budget) + " > /dev/null 2>&1";
  ASSERT_EQ(sh(kEgmopt + " optimize " + whole + b), 0);
  const pid_t pid = spawn(kEgmopt + " optimize " + cut + b);
  ASSERT_GT(pid, 0);
  const fs::path log = dir / "cut" / "evaluations.jsonl";
  for (int k = 0; k < 60000 && log_lines(log) < kill_after; ++k) usleep(10000);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the study ended before the kill: nothing was cut";
  const std::size_t before = log_lines(log);
  ASSERT_GE(before, kill_after);
  ASSERT_LT(before, budget) << "killed after its last evaluation: resume is not tested";
  EXPECT_FALSE(fs::exists(dir / "cut" / "pareto.json"));
  ASSERT_EQ(sh(kEgmopt + " optimize " + cut + " --resume" + b), 0);
  std::set<std::string> keys;
  const std::size_t after = log_lines(log, &keys);
  EXPECT_EQ(after, keys.size()) << "an evaluation was run twice";
  EXPECT_EQ(after, budget);
  EXPECT_EQ(read_json(dir / "cut" / "run.json").at("evaluations_reused_from_log").get<std::size_t>(), before);
  const auto a = read_json(dir / "whole" / "pareto.json"), c = read_json(dir / "cut" / "pareto.json");
  ASSERT_EQ(a.at("front").size(), c.at("front").size());
  for (std::size_t i = 0; i < a["front"].size(); ++i) EXPECT_EQ(a["front"][i]["objectives"], c["front"][i]["objectives"]);
}

// The full evaluation's contract, checked from outside the solver
// (docs/model.md §11-§12):
// (1) every step of the last period is in equilibrium: from the loads the
//     record holds (with ModelOptions::verify_step_equilibrium, those of an
//     evaluation at the step's final state and rates), film + contact + face
//     - balance - friction vanishes in the force and both first moments, to
//     step_tolerance of the balance force (of the balance force x (d + R) for
//     the moments: the solver's own scales);
// (2) the state is periodic: marching one more period from the reported end
//     state (gaps, rates, every step's deformation and temperatures) returns
//     to it within periodic_tolerance of the mean gap.
// The bushing approaches its periodic state slowly (squeeze damping against
// the film's stiffness: Case 1B moves ~3 % of its distance to it per
// period), so a state within the tolerance drifts far less than the
// tolerance in one period; *drift gets the largest drift / mean gap for a
// sharper bound where a test knows its case. Returns the re-marched result.
inline egm::Result expect_periodic_equilibrium(const egm::Design& d, const egm::OperatingCondition& op,
                                               const egm::ModelOptions& o, const egm::Result& r,
                                               double* drift = nullptr) {
  using namespace egm;
  EXPECT_TRUE(o.verify_step_equilibrium) << "test setup: the records' loads must be the final states'";
  EXPECT_EQ(r.last_period.size(), static_cast<std::size_t>(o.steps_per_period));
  const GearPair pair(d.gears);
  const double arm = pair.centre_distance() + pair.gear().tip_radius();
  for (const StepRecord& s : r.last_period) {
    const double scale = std::abs(s.balance.force_n);
    const double rf = s.film.force_n + s.contact.force_n + s.face.force_n - s.balance.force_n - s.friction.force_n;
    const double ry = s.film.first_moment_y_nm + s.contact.first_moment_y_nm + s.face.first_moment_y_nm -
                      s.balance.first_moment_y_nm - s.friction.first_moment_y_nm;
    const double rx = s.film.first_moment_x_nm + s.contact.first_moment_x_nm + s.face.first_moment_x_nm -
                      s.balance.first_moment_x_nm - s.friction.first_moment_x_nm;
    EXPECT_LE(std::abs(rf) / scale, o.step_tolerance) << "force, step at " << s.phi_deg << " deg";
    EXPECT_LE(std::abs(ry) / (scale * arm), o.step_tolerance) << "moment about x, step at " << s.phi_deg << " deg";
    EXPECT_LE(std::abs(rx) / (scale * arm), o.step_tolerance) << "moment about y, step at " << s.phi_deg << " deg";
  }
  EXPECT_TRUE(r.end_state) << "a march that ran to its end reports its end state";
  if (!r.end_state) return {};
  ModelOptions again = o;
  again.restart = r.end_state;
  again.max_periods = 1;
  const Result p = evaluate(d, op, again);
  EXPECT_NE(p.status, EvalStatus::Failed) << p.message;
  if (p.last_period.empty()) return p;
  const BushingState& a = r.end_state->bushing;
  const StepRecord& e = p.last_period.back();
  const double h_end[3] = {a.h0_m, a.h1_m, a.h2_m};
  const double hbar = (a.h0_m + a.h1_m + a.h2_m) / 3;
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(e.h_m[k] - h_end[k]), o.periodic_tolerance * hbar) << "h" << k << " after one more period";
    worst = std::max(worst, std::abs(e.h_m[k] - h_end[k]) / hbar);
  }
  if (d.asymmetric()) {
    EXPECT_LE(std::abs(e.hb_m - a.hb_m), o.periodic_tolerance * hbar) << "h_B after one more period";
    worst = std::max(worst, std::abs(e.hb_m - a.hb_m) / hbar);
  }
  std::printf("  one more period from the end state: largest drift %.3g of the mean gap (tolerance %.3g)\n", worst,
              o.periodic_tolerance);
  if (drift) *drift = worst;
  return p;
}

}  // namespace egm_test
