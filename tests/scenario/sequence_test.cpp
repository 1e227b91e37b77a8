// Sequences of operating conditions that pass the converged state on (issue
// 10, seed §7.2): evaluate()'s initial state, `egmopt sweep` kind "sequence"
// (optimizer/src/sweep.cpp), its outputs and its bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/input_error.hpp"
#include "egmopt/sweep.hpp"

using namespace egm;
namespace fs = std::filesystem;

namespace {

const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";
const std::string kBin = std::string(EGM_BINARY_DIR) + "/egmopt";

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& args, const fs::path& log) {
  const int rc = std::system((kBin + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WEXITSTATUS(rc);
}

// Case 1B as a friction-loaded bearing block: a machine whose march is cheap.
Design block() {
  Design d = load_design(kDesigns + "case1b.toml");
  d.bushing.type = BushingType::BearingBlock;
  FrictionSpec f;
  f.coefficient = 0.1;
  f.breakaway_velocity_m_per_s = 1.6e-3;
  f.radial_area_m2 = 800e-6;
  d.bushing.friction = f;
  return d;
}

// A short transient sequence study on it: 100 -> 150 bar at 1000 rpm.
egmopt::SweepStudy study(bool carry) {
  egmopt::SweepStudy st;
  st.kind = "sequence";
  st.models = {"mixed"};
  st.cavitation = "none";
  st.march = "transient";
  st.max_periods = 4;
  st.carry_state = carry;
  egmopt::SweepStudy::Leg leg;
  leg.name = "up";
  leg.speed_rad_per_s = 1000 * kPi / 30;
  leg.inlet_pressure_pa = kAtmosphere_Pa;
  leg.outlet_pressures_pa = {kAtmosphere_Pa + 100e5, kAtmosphere_Pa + 150e5};
  leg.initial_gap_m = 2e-6;
  st.legs = {leg};
  return st;
}

}  // namespace

// Carried: the second condition's march starts exactly at the first one's
// final state (h and rates); not carried: at the leg's uniform start gap.
TEST(Sequence, CarriedStateIsHandedOver) {
  const Design d = block();
  const std::vector<Result> on = egmopt::run_sequence_leg(study(true), study(true).legs[0], d);
  ASSERT_EQ(on.size(), 2u);
  for (const Result& r : on) ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  EXPECT_EQ(on[0].start_state.h0_m, 2e-6);
  EXPECT_EQ(on[0].start_state.h1_m, 2e-6);
  EXPECT_EQ(on[1].start_state.h0_m, on[0].snapshot_state.h0_m);
  EXPECT_EQ(on[1].start_state.h1_m, on[0].snapshot_state.h1_m);
  EXPECT_EQ(on[1].start_state.h2_m, on[0].snapshot_state.h2_m);
  EXPECT_NE(on[0].snapshot_state.h0_m, 2e-6) << "the first condition moved the block";
  EXPECT_NE(on[0].snapshot_state.dh0_m_per_s, 0.0) << "the final rates are carried too";
  // the carried march continues from there: its first step lies next to the
  // carried state, far closer than to the uniform start gap
  const double from_carried = std::abs(on[1].history.front().h_m[0] - on[0].snapshot_state.h0_m);
  EXPECT_LT(from_carried, 0.2 * std::abs(on[0].snapshot_state.h0_m - 2e-6));

  const std::vector<Result> off = egmopt::run_sequence_leg(study(false), study(false).legs[0], d);
  ASSERT_EQ(off.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(off[k].start_state.h0_m, 2e-6);
    EXPECT_EQ(off[k].start_state.h1_m, 2e-6);
    EXPECT_EQ(off[k].start_state.h2_m, 2e-6);
  }
  // the first condition is the same either way; the second differs
  EXPECT_EQ(off[0].snapshot_state.h0_m, on[0].snapshot_state.h0_m);
  EXPECT_NE(off[1].snapshot_state.h0_m, on[1].snapshot_state.h0_m);
}

// A carried sequence of one condition is a plain evaluation with the same
// options written out by hand (bit-identical).
TEST(Sequence, SingleConditionEqualsPlainEvaluation) {
  const Design d = block();
  egmopt::SweepStudy st = study(true);
  st.legs[0].outlet_pressures_pa.resize(1);
  const std::vector<Result> seq = egmopt::run_sequence_leg(st, st.legs[0], d);
  ASSERT_EQ(seq.size(), 1u);
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  o.thermal = false;
  o.max_periods = 4;
  o.initial_gap_m = 2e-6;
  o.quasi_static_start = false;
  o.periodic_solver = ModelOptions::PeriodicSolver::PlainMarch;
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  const Result r = evaluate(d, op, o);
  ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  EXPECT_EQ(seq[0].status, r.status);
  EXPECT_EQ(seq[0].periods, r.periods);
  ASSERT_EQ(seq[0].history.size(), r.history.size());
  for (std::size_t k = 0; k < r.history.size(); ++k)
    for (int i = 0; i < 3; ++i) EXPECT_EQ(seq[0].history[k].h_m[i], r.history[k].h_m[i]);
  EXPECT_EQ(seq[0].metrics.gaps[0].total_power_w, r.metrics.gaps[0].total_power_w);
  // and the default periodic evaluation is untouched by an absent initial state
  ModelOptions p;
  p.film.cavitation = CavitationModel::None;
  p.thermal = false;
  ModelOptions q = p;
  q.initial_state.reset();
  const Result a = evaluate(d, op, p), b = evaluate(d, op, q);
  EXPECT_EQ(a.snapshot_state.h0_m, b.snapshot_state.h0_m);
}

// The command: CSV with h_rel (0 at the leg's first condition), the second
// row starting where the first ended, and the plot.
TEST(Sequence, CommandWritesCsvAndPlot) {
  const fs::path dir = fs::temp_directory_path() / "egm_sequence_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path study_path = dir / "seq.toml";
  std::ofstream(study_path) << "[study]\nname = \"seq\"\nkind = \"sequence\"\ndesign = \"" << kDesigns + "case1b.toml"
                            << "\"\noutput = \"" << (dir / "out").string() << "\"\n"
                            << "[model]\ncavitation = \"none\"\nmax_periods = 3\n"
                            << "[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\npressures_bar = [100.0, 150.0, 100.0]\ninitial_gap_um = 2.0\n";
  const fs::path log = dir / "log.txt";
  ASSERT_EQ(run("sweep " + study_path.string() + " --quiet --threads 1", log), 0) << read(log);
  EXPECT_TRUE(fs::exists(dir / "out" / "h_rel.png"));
  std::ifstream csv(dir / "out" / "sequence.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("leg,index,direction,pressure_bar", 0), 0u) << line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    std::stringstream ls(line);
    std::vector<std::string> f;
    for (std::string v; std::getline(ls, v, ',');) f.push_back(v);
    rows.push_back(f);
  }
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0][2], "rising");
  EXPECT_EQ(rows[1][2], "rising");
  EXPECT_EQ(rows[2][2], "falling");
  EXPECT_EQ(std::stod(rows[0][11]), 0.0) << "h_rel of the first condition";
  EXPECT_EQ(rows[1][7], rows[0][8]) << "start h0 of the second = final h0 of the first";
  EXPECT_EQ(rows[2][7], rows[1][8]);
  EXPECT_NEAR(std::stod(rows[1][11]), std::stod(rows[1][8]) - std::stod(rows[0][8]), 1e-5);
}

// Bad sequence studies: one line naming file, line, key; exit code 2.
TEST(Sequence, BadStudyFiles) {
  const fs::path dir = fs::temp_directory_path() / "egm_sequence_bad";
  fs::create_directories(dir);
  auto error_of = [&](const std::string& name, const std::string& legs) {
    const fs::path p = dir / (name + ".toml");
    std::ofstream(p) << "[study]\nname = \"bad\"\nkind = \"sequence\"\ndesign = \"" << kDesigns + "case1b.toml"
                     << "\"\noutput = \"" << (dir / "out").string() << "\"\n" << legs;
    const fs::path log = dir / (name + ".log");
    const int rc = run("sweep " + p.string() + " --quiet", log);
    EXPECT_EQ(rc, 2) << name << ": " << read(log);
    return std::make_pair(p.string(), read(log));
  };
  {
    const auto [p, e] = error_of("nolegs", "");
    EXPECT_NE(e.find("legs"), std::string::npos) << e;
    EXPECT_NE(e.find("expected at least one [[legs]] table"), std::string::npos) << e;
  }
  {
    const auto [p, e] = error_of("badkey", "[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\npressures_bar = [100.0]\n"
                                           "initial_gap_um = 2.0\nstart_gap_um = 1.0\n");
    EXPECT_NE(e.find(p + ":11: legs[1].start_gap_um: unknown key"), std::string::npos) << e;
  }
  {
    const auto [p, e] = error_of("badp", "[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\npressures_bar = [100.0, -5.0]\n"
                                         "initial_gap_um = 2.0\n");
    EXPECT_NE(e.find(p + ":9: legs[1].pressures_bar: expected pressures in [0, 2000] bar"), std::string::npos) << e;
  }
  {
    const auto [p, e] = error_of("badmarch", "[model]\nmarch = \"quasi\"\n[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\n"
                                             "pressures_bar = [100.0]\ninitial_gap_um = 2.0\n");
    EXPECT_NE(e.find(p + ":7: model.march"), std::string::npos) << e;
    EXPECT_NE(e.find("transient"), std::string::npos) << e;
  }
  {  // case1b has no [bushing.friction] to override
    const auto [p, e] = error_of("nofriction", "[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\npressures_bar = [100.0]\n"
                                               "initial_gap_um = 2.0\nfriction_coefficient = 0.02\n");
    EXPECT_NE(e.find(p + ":11: legs[1].friction_coefficient: the design"), std::string::npos) << e;
    EXPECT_NE(e.find("has no [bushing.friction]"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), e.size() - 1) << "one line: " << e;
  }
}

// The shipped hysteresis study reads, with the seed's parameters (Tables
// 7.1-7.2: p_ref = 207 bar, n_ref = 10000 rpm, h_ref = 3 um, v_ref = 5 mm/s).
TEST(Sequence, ShippedHysteresisStudyReads) {
  const egmopt::SweepStudy st = egmopt::read_sweep_study(std::string(EGM_SOURCE_DIR) + "/studies/case2_friction_hysteresis.toml");
  ASSERT_EQ(st.kind, "sequence");
  ASSERT_GE(st.legs.size(), 2u);
  EXPECT_TRUE(st.carry_state);
  const Design base = load_design(st.design_path);
  const auto& a = st.legs[0];
  EXPECT_NEAR(a.speed_rad_per_s * 30 / kPi, 0.55 * 10000, 1e-9);
  EXPECT_NEAR((a.inlet_pressure_pa - kAtmosphere_Pa) / 1e5, 0.037 * 207, 0.01);
  ASSERT_EQ(a.outlet_pressures_pa.size(), 7u);
  for (int k = 0; k < 7; ++k)
    EXPECT_NEAR((a.outlet_pressures_pa[k] - kAtmosphere_Pa) / 1e5, 207 * (0.1 * (k < 4 ? k + 1 : 7 - k)), 0.01) << k;
  EXPECT_NEAR(a.initial_gap_m, 0.33 * 3e-6, 1e-12);
  const Design da = egmopt::sequence_design(base, a);
  EXPECT_EQ(da.bushing.friction->coefficient, 0.025);
  EXPECT_NEAR(da.bushing.friction->breakaway_velocity_m_per_s, 0.32 * 5e-3, 1e-15);
  const auto& b = st.legs[1];
  EXPECT_NEAR(b.speed_rad_per_s * 30 / kPi, 0.78 * 10000, 1e-9);
  EXPECT_NEAR((b.inlet_pressure_pa - kAtmosphere_Pa) / 1e5, 0.05 * 207, 0.01);
  EXPECT_EQ(egmopt::sequence_design(base, b).bushing.friction->coefficient, 0.009);
}

// Nose pressure (seed §7.2.4): the LP balance area at p_in + x (p_out - p_in).
// The balance force the march reports is that closed form, and the extra push
// closes the gap.
TEST(Sequence, NosePressureLoadsTheLpArea) {
  Design d = load_design(kDesigns + "case1b.toml");
  EXPECT_EQ(d.bushing.balance.lp_pressure_fraction, 0.0) << "default: the inlet pressure";
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.inlet_pressure_pa = kAtmosphere_Pa + 2e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  o.thermal = false;
  const Result a = evaluate(d, op, o);
  d.bushing.balance.lp_pressure_fraction = 0.3;
  const Result b = evaluate(d, op, o);
  ASSERT_EQ(a.status, EvalStatus::Converged) << a.message;
  ASSERT_EQ(b.status, EvalStatus::Converged) << b.message;
  const Balance& bal = d.bushing.balance;
  const double p_nose = op.inlet_pressure_pa + 0.3 * (op.outlet_pressure_pa - op.inlet_pressure_pa);
  const double expect = (op.outlet_pressure_pa - op.case_pressure_pa) * bal.hp_area_m2 + (p_nose - op.case_pressure_pa) * bal.lp_area_m2;
  EXPECT_NEAR(b.last_period.front().balance.force_n / expect, 1.0, 1e-12);
  EXPECT_LT(b.metrics.gaps[0].h_avg_m, a.metrics.gaps[0].h_avg_m);
}

TEST(Sequence, NosePressureListIsChecked) {
  const fs::path dir = fs::temp_directory_path() / "egm_sequence_bad";
  fs::create_directories(dir);
  const fs::path p = dir / "nose.toml";
  std::ofstream(p) << "[study]\nname = \"bad\"\nkind = \"sequence\"\ndesign = \"" << kDesigns + "case1b.toml"
                   << "\"\n[[legs]]\nname = \"a\"\nspeed_rpm = 1000.0\npressures_bar = [100.0, 100.0, 100.0]\n"
                   << "initial_gap_um = 2.0\nnose_pressure_percent = [0.0, 10.0]\n";
  try {
    egmopt::read_sweep_study(p.string());
    ADD_FAILURE() << "a nose list of the wrong length was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":10: legs[1].nose_pressure_percent: expected one value or one per pressure (3)"),
              std::string::npos) << e.what();
  }
}
