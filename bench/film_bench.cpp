// One film solve on Case 1B (drive gear, 200 bar, 2000 rpm, tilted 3-5 um gap)
// at the default grid and refined (refine=1: 4x cells, refine=2: 16x).
// Reports time per solve, unknowns and the process's peak RSS.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/gap.hpp"
#include "egm/zoom.hpp"

namespace {

struct Setup {
  egm::Design d;
  egm::GearPair pair;
  egm::GapGrid gg;
  egm::FilmProblem pr;
  explicit Setup(int refine)
      : d(egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml")), pair(d.gears) {
    egm::GridOptions o;
    o.refine = refine;
    gg = egm::build_gap_grid(d, pair, 0, 0.05, o);
    egm::OperatingCondition op;
    op.outlet_pressure_pa = egm::kAtmosphere_Pa + 200e5;
    op.speed_rad_per_s = 2000 * egm::kPi / 30;
    egm::BushingState s;
    s.h0_m = 3e-6; s.h1_m = 5e-6; s.h2_m = 4e-6;
    const egm::BoundaryPressures bp = egm::boundary_pressures(d, pair, gg, op);
    pr = egm::make_gap_film_problem(d, pair, gg, bp, s, op);
    pr.grid = &gg.grid;
  }
};

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void BM_FilmSolve(benchmark::State& st) {
  Setup s(static_cast<int>(st.range(0)));
  egm::FilmOptions o;
  if (st.range(1) == 1) o.linear_solver = egm::LinearSolverKind::ConjugateGradient;
  egm::FilmSolution sol;
  for (auto _ : st) {
    sol = egm::solve_film(s.pr, o);
    benchmark::DoNotOptimize(sol.p_pa.data());
  }
  if (!sol.summary.ok()) st.SkipWithError(sol.summary.BriefReport().c_str());
  st.counters["unknowns"] = sol.summary.unknowns;
  st.counters["picard_it"] = sol.summary.picard_iterations;
  st.counters["factor_ms"] = sol.summary.factorization_time_s * 1e3;
  st.counters["peak_rss_MB"] = peak_rss_mb();
  st.SetComplexityN(sol.summary.unknowns);
}
BENCHMARK(BM_FilmSolve)->ArgsProduct({{0, 1, 2}, {0}})->ArgNames({"refine", "cg"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FilmSolve)->Args({0, 1})->ArgNames({"refine", "cg"})->Unit(benchmark::kMillisecond);

void BM_GapGrid(benchmark::State& st) {
  Setup s(static_cast<int>(st.range(0)));
  egm::GridOptions o;
  o.refine = static_cast<int>(st.range(0));
  for (auto _ : st) {
    auto g = egm::build_gap_grid(s.d, s.pair, 0, 0.05, o);
    benchmark::DoNotOptimize(g.cell_patch.data());
  }
}
BENCHMARK(BM_GapGrid)->Arg(0)->Arg(1)->ArgName("refine")->Unit(benchmark::kMillisecond);

void BM_FixedGapEvaluation(benchmark::State& st) {
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + 200e5;
  op.speed_rad_per_s = 2000 * egm::kPi / 30;
  egm::BushingState s;
  s.h0_m = 3e-6; s.h1_m = 5e-6; s.h2_m = 4e-6;
  egm::FixedGapOptions o;
  for (auto _ : st) {
    auto r = egm::evaluate_fixed_gap(d, op, s, 0.05, o);
    benchmark::DoNotOptimize(r.torque_n_m);
  }
}
BENCHMARK(BM_FixedGapEvaluation)->Unit(benchmark::kMillisecond);

// The mesh zones' refinement of one gear's leakage power (egm/zoom.hpp), on
// its own: Case 1B at its 100 bar 1000 rpm equilibrium gap (0.79 / 4.16 /
// 2.47 um), rigid, isothermal, JFO, shaft angle 0, the driven gear (a tooth
// space on the line of centres reaches into both grooves), down to 5 um
// cells. Counters: levels, fine solves and their unknowns.
void BM_ZoomLeakagePower(benchmark::State& st) {
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * egm::kPi / 30;
  egm::BushingState s;
  s.h0_m = 0.79e-6; s.h1_m = 4.16e-6; s.h2_m = 2.47e-6;
  egm::FixedGapOptions o;
  o.grid.refine = static_cast<int>(st.range(0));
  o.film.cavitation = egm::CavitationModel::MassConserving;
  o.zoom.enabled = false;
  const egm::FixedGapResult r = egm::evaluate_fixed_gap(d, op, s, 0.0, o);
  const egm::GearGapResult& G = r.gears[1];
  egm::ZoomResult z;
  for (auto _ : st) {
    z = egm::zoom_leakage_power(d, egm::GearPair(d.gears), *G.gap, G.problem, G.film, o.film, op.speed_rad_per_s);
    benchmark::DoNotOptimize(z.leakage_power_w);
  }
  if (!z.ok) st.SkipWithError(z.message.c_str());
  st.counters["levels"] = z.levels;
  st.counters["fine_solves"] = z.fine_solves;
  st.counters["fine_unknowns"] = z.fine_cells;
}
BENCHMARK(BM_ZoomLeakagePower)->Arg(0)->Arg(1)->ArgName("refine")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
