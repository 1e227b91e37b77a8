// Cost of the thermal model (issue: at most +50 % on an evaluation): the full
// evaluation of Case 1B at 100 bar, 1000 rpm, isothermal vs thermal, with and
// without JFO cavitation, on one core (CPU time is the figure to read on a
// shared machine); and one energy-equation solve of a gear's gap.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/thermal.hpp"

namespace {

egm::OperatingCondition op_at(double bar, double rpm) {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + bar * 1e5;
  op.speed_rad_per_s = rpm * egm::kPi / 30;
  return op;
}

// Args: thermal (0/1), jfo (0/1), pressure bar, speed rpm.
void BM_Evaluation(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::ModelOptions o;
  o.thermal = st.range(0) != 0;
  o.film.cavitation = st.range(1) ? egm::CavitationModel::MassConserving : egm::CavitationModel::None;
  egm::Result r;
  for (auto _ : st) {
    r = egm::evaluate(d, op_at(static_cast<double>(st.range(2)), static_cast<double>(st.range(3))), o);
    const double power = r.metrics.total_power_w;  // a copy: DoNotOptimize's "+m,r" asm on a struct member clobbered it here
    benchmark::DoNotOptimize(power);
  }
  if (r.status == egm::EvalStatus::Failed) st.SkipWithError(r.message.c_str());
  const egm::Metrics& m = r.metrics;
  st.counters["periods"] = r.periods;
  st.counters["film_solves"] = r.film_solves;
  st.counters["thermal_s"] = r.thermal_time_in_seconds;
  st.counters["P_W"] = m.total_power_w;
  st.counters["Q_mlpm"] = m.drain_leakage_m3_per_s * 6e7;
  st.counters["hmin_um"] = m.h_min_m * 1e6;
  st.counters["Tmax_C"] = o.thermal ? m.max_film_temperature_k - 273.15 : 0.0;
  st.counters["Tmean_C"] = o.thermal ? m.mean_film_temperature_k - 273.15 : 0.0;
  st.counters["balance"] = m.heat_balance_error;
}
BENCHMARK(BM_Evaluation)
    ->Args({0, 0, 100, 1000})->Args({1, 0, 100, 1000})->Args({0, 1, 100, 1000})->Args({1, 1, 100, 1000})
    ->ArgNames({"thermal", "jfo", "bar", "rpm"})->Unit(benchmark::kSecond)->Iterations(1);

// One energy solve: Case 1B drive gear, tilted gap 2/6/3 um, 200 bar, 2000 rpm, JFO film.
void BM_EnergySolve(benchmark::State& st) {
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  const egm::GearPair pair(d.gears);
  const egm::GapGrid gg = egm::build_gap_grid(d, pair, 0, 0.0, egm::GridOptions{});
  const auto op = op_at(200, 2000);
  egm::BushingState s;
  s.h0_m = 2e-6; s.h1_m = 6e-6; s.h2_m = 3e-6;
  const auto bp = egm::boundary_pressures(d, pair, gg, op);
  const egm::FilmProblem pr = egm::make_gap_film_problem(d, pair, gg, bp, s, op);
  egm::FilmOptions fo;
  fo.cavitation = egm::CavitationModel::MassConserving;
  const egm::FilmSolution sol = egm::solve_film(pr, fo);
  const egm::ThermalOptions to;
  const egm::ThermalProblem tp = egm::make_gap_thermal_problem(d, op, pr, sol, fo, nullptr, to);
  egm::ThermalSolution T;
  for (auto _ : st) {
    T = egm::solve_film_temperature(tp, to);
    benchmark::DoNotOptimize(T.max_temperature_k);
  }
  if (!T.ok()) st.SkipWithError(T.message.c_str());
  st.counters["unknowns"] = sol.summary.unknowns;
  st.counters["balance"] = T.balance_error;
}
BENCHMARK(BM_EnergySolve)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
