// One energy-equation solve of a gear's gap. The cost of the thermal model on
// a whole evaluation (thermal vs isothermal) is BM_FullEvaluation in
// evaluate_bench.
#include <benchmark/benchmark.h>

#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/thermal.hpp"

namespace {

egm::OperatingCondition op_at(double bar, double rpm) {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + bar * 1e5;
  op.speed_rad_per_s = rpm * egm::kPi / 30;
  return op;
}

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
    const double tmax = T.max_temperature_k;  // a copy (DoNotOptimize's asm may clobber a member in place)
    benchmark::DoNotOptimize(tmax);
  }
  if (!T.ok()) st.SkipWithError(T.message.c_str());
  st.counters["unknowns"] = sol.summary.unknowns;
  st.counters["balance"] = T.balance_error;
}
BENCHMARK(BM_EnergySolve)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
