// One full evaluation (force balance, march to the periodic steady state)
// of Case 1B at one operating condition, on one core, isothermal and thermal,
// with and without JFO cavitation (CPU time is the figure to read on a shared
// machine); and a cavitating film
// solve against a non-cavitating one (issue 4's cost ratio).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egmopt/huge_pages.hpp"

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}
// page faults so far (thousands): first touches of the heap, ~37k with 4 KB pages
double minor_faults_k() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_minflt) / 1000.0;
}

// Skipped unless the evaluation converged; the counters every timed
// evaluation reports.
void report_evaluation(benchmark::State& st, const egm::Result& r) {
  if (r.status != egm::EvalStatus::Converged) st.SkipWithError(r.message.c_str());
  st.counters["periods"] = r.periods;
  st.counters["film_solves"] = r.film_solves;
  st.counters["P_W"] = r.metrics.gaps[0].total_power_w;
  st.counters["hmin_um"] = r.metrics.gaps[0].h_min_m * 1e6;
  st.counters["peak_rss_MB"] = peak_rss_mb();
  st.counters["faults_k"] = minor_faults_k();
}

egm::OperatingCondition op_at(double bar, double rpm) {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + bar * 1e5;
  op.speed_rad_per_s = rpm * egm::kPi / 30;
  return op;
}

// Args: thermal (0/1), jfo (0/1), pressure bar, speed rpm: the thermal
// model's cost is the thermal:1 row over the thermal:0 row.
void BM_FullEvaluation(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::ModelOptions o;
  o.thermal = st.range(0) != 0;
  o.film.cavitation = st.range(1) ? egm::CavitationModel::MassConserving : egm::CavitationModel::None;
  egm::Result r;
  for (auto _ : st) {
    r = egm::evaluate(d, op_at(static_cast<double>(st.range(2)), static_cast<double>(st.range(3))), o);
    const double power = r.metrics.gaps[0].total_power_w;  // a copy: DoNotOptimize's "+m,r" asm on a struct member clobbered it here
    benchmark::DoNotOptimize(power);
  }
  if (r.status == egm::EvalStatus::Failed) st.SkipWithError(r.message.c_str());
  const egm::Metrics& m = r.metrics;
  st.counters["periods"] = r.periods;
  st.counters["film_solves"] = r.film_solves;
  st.counters["thermal_s"] = r.thermal_time_s;
  st.counters["P_W"] = m.gaps[0].total_power_w;
  st.counters["Q_mlpm"] = m.gaps[0].drain_leakage_m3_per_s * 6e7;
  st.counters["hmin_um"] = m.gaps[0].h_min_m * 1e6;
  st.counters["Tmax_C"] = o.thermal ? m.gaps[0].max_film_temperature_k - 273.15 : 0.0;
  st.counters["Tmean_C"] = o.thermal ? m.gaps[0].mean_film_temperature_k - 273.15 : 0.0;
  st.counters["balance"] = m.gaps[0].heat_balance_error;
  st.counters["peak_rss_MB"] = peak_rss_mb();
  st.counters["faults_k"] = minor_faults_k();
}
BENCHMARK(BM_FullEvaluation)
    ->Args({0, 0, 100, 1000})->Args({1, 0, 100, 1000})->Args({0, 1, 100, 1000})->Args({1, 1, 100, 1000})
    ->Args({0, 1, 200, 2000})->Args({1, 1, 200, 2000})
    ->ArgNames({"thermal", "jfo", "bar", "rpm"})->Unit(benchmark::kSecond)->Iterations(1);

// The default model's evaluation as a study's thread runs it: after another
// design on the same thread (the HP balance area 1 % larger, evaluated
// untimed), so that the per-thread caches of the film's matrix patterns
// (orderings and symbolic analyses) are warm, while everything that depends
// on the design's state (films, temperatures) is new. Case 1B, thermal, JFO.
void BM_FullEvaluationAfterAnotherDesign(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::Design other = d;
  other.bushing.balance.hp_area_m2 *= 1.01;
  egm::ModelOptions o;
  o.thermal = true;
  o.film.cavitation = egm::CavitationModel::MassConserving;
  const egm::OperatingCondition op = op_at(100, 1000);
  egm::Result r;
  for (auto _ : st) {
    st.PauseTiming();
    const egm::Result warm = egm::evaluate(other, op, o);
    benchmark::DoNotOptimize(warm.metrics.gaps[0].total_power_w);
    st.ResumeTiming();
    r = egm::evaluate(d, op, o);
    const double power = r.metrics.gaps[0].total_power_w;
    benchmark::DoNotOptimize(power);
  }
  report_evaluation(st, r);
}
BENCHMARK(BM_FullEvaluationAfterAnotherDesign)->Unit(benchmark::kSecond)->Iterations(1);

// Case 1B's FE influence matrices at the default resolution, from the cache
// (the first run builds them, outside the timing); null after a skip.
std::shared_ptr<const egm::DeformationModel> case1b_deformation(benchmark::State& st, const egm::Design& d) {
  egm::StructureOptions so;
  so.cache_dir = egm::default_structure_cache_dir();
  auto model = std::make_shared<egm::DeformationModel>(d, so);
  if (!model->ok()) { st.SkipWithError(model->report().c_str()); return nullptr; }
  return model;
}
// The timed evaluations at op, skipped unless the last converged; the
// counters every such benchmark reports.
egm::Result timed_evaluation(benchmark::State& st, const egm::Design& d, const egm::OperatingCondition& op,
                             const egm::ModelOptions& o) {
  egm::Result r;
  for (auto _ : st) {
    r = egm::evaluate(d, op, o);
    const double power = r.metrics.gaps[0].total_power_w;
    benchmark::DoNotOptimize(power);
  }
  report_evaluation(st, r);
  return r;
}
// The same at (range(0) bar, range(1) rpm): the deformation benchmarks.
egm::Result timed_deformation_evaluation(benchmark::State& st, const egm::Design& d, const egm::ModelOptions& o) {
  return timed_evaluation(st, d, op_at(static_cast<double>(st.range(0)), static_cast<double>(st.range(1))), o);
}

// The thermal evaluation with the thermal deformation of bushing and gears
// (default FE resolution, influence matrices from the cache; the first run
// builds them, outside the timing), elastically rigid: Case 1B.
void BM_ThermalDeformationEvaluation(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::ModelOptions o;
  o.film.cavitation = st.range(2) ? egm::CavitationModel::MassConserving : egm::CavitationModel::None;
  o.deformation = case1b_deformation(st, d);
  if (!o.deformation) return;
  o.elastic = false;
  const egm::Result r = timed_deformation_evaluation(st, d, o);
  st.counters["uT_min_um"] = r.metrics.gaps[0].thermal_deformation_min_m * 1e6;
  st.counters["uT_max_um"] = r.metrics.gaps[0].thermal_deformation_max_m * 1e6;
}
BENCHMARK(BM_ThermalDeformationEvaluation)->Args({100, 1000, 0})->Args({100, 1000, 1})->ArgNames({"bar", "rpm", "jfo"})->Unit(benchmark::kSecond)->Iterations(1);

// The elastic (EHD) full evaluation: Case 1B, isothermal, JFO, the bushing's
// and gears' deformation coupled at every step (Anderson-accelerated). The
// influence matrices come from the cache (built once, ~10 s, not timed).
void BM_ElasticEvaluation(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  egm::ModelOptions o;
  o.thermal = false;
  o.film.cavitation = egm::CavitationModel::MassConserving;
  o.deformation = case1b_deformation(st, d);
  if (!o.deformation) return;
  o.elastic = true;
  o.thermal_deformation = false;
  const egm::Result r = timed_deformation_evaluation(st, d, o);
  st.counters["u_max_um"] = r.metrics.gaps[0].elastic_deformation_max_m * 1e6;
}
BENCHMARK(BM_ElasticEvaluation)->Args({100, 1000})->Args({200, 2000})->ArgNames({"bar", "rpm"})->Unit(benchmark::kSecond)->Iterations(1);

// The asymmetric machine (Case 2: floating block on gap A, solid bearing on
// gap B, 4 DOF) at 0.3 p_ref, 0.78 n_ref, inlet 0.05 p_ref, JFO, rigid: arg
// thermal 0 (isothermal) or 1 (both gaps' films thermal; 20 periods allowed,
// it needs 14).
void BM_AsymmetricEvaluation(benchmark::State& st) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  egm::ModelOptions o;
  o.thermal = st.range(0) != 0;
  o.film.cavitation = egm::CavitationModel::MassConserving;
  o.max_periods = 20;
  egm::OperatingCondition op = op_at(62.1, 7800);
  op.inlet_pressure_pa = egm::kAtmosphere_Pa + 10.35e5;
  const egm::Result r = timed_evaluation(st, d, op, o);
  st.counters["P_machine_W"] = r.metrics.machine_total_power_w;
  st.counters["hB_um"] = r.snapshot_state.hb_m * 1e6;
  st.counters["TmaxB_C"] = o.thermal ? r.metrics.gaps[1].max_film_temperature_k - 273.15 : 0.0;
}
BENCHMARK(BM_AsymmetricEvaluation)->Arg(0)->Arg(1)->ArgName("thermal")->Unit(benchmark::kSecond)->Iterations(1);

// Case 1A at 0.4 p_ref, 300 rpm, tilted gap 0.8/6/3 um (cavitates ~6 %).
void BM_CavitatingFilm(benchmark::State& st) {
  const egm::Design d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1a.toml");
  const egm::GearPair pair(d.gears);
  egm::GridOptions grid;
  grid.refine = static_cast<int>(st.range(1));
  const egm::GapGrid gg = egm::build_gap_grid(d, pair, 0, 0.0, grid);
  const auto op = op_at(120, 300);
  egm::BushingState s;
  s.h0_m = 0.8e-6; s.h1_m = 6e-6; s.h2_m = 3e-6;
  const auto bp = egm::boundary_pressures(d, pair, gg, op);
  egm::FilmProblem pr = egm::make_gap_film_problem(d, pair, gg, bp, s, op);
  egm::FilmOptions o;
  o.cavitation = static_cast<egm::CavitationModel>(st.range(0));
  egm::FilmSolution sol;
  for (auto _ : st) {
    sol = egm::solve_film(pr, o);
    benchmark::DoNotOptimize(sol.p_pa.data());
  }
  if (!sol.summary.ok()) st.SkipWithError(sol.summary.BriefReport().c_str());
  st.counters["cavitated_cells"] = sol.summary.cavitated_cells;
  st.counters["iterations"] = sol.summary.newton_iterations;
  st.counters["row_updates"] = sol.summary.jfo_row_updates;
}
// Args: model (0 none, 1 Swift-Stieber, 2 JFO), grid refinement (4^N cells).
BENCHMARK(BM_CavitatingFilm)
    ->ArgsProduct({{0, 1, 2}, {0}})
    ->Args({0, 1})
    ->Args({2, 1})
    ->ArgNames({"model", "refine"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

// As the command line (egmopt): restarted with transparent huge pages for
// the heap (egmopt/huge_pages.hpp; EGM_HUGE_PAGES=0 to measure without).
int main(int argc, char** argv) {
  egmopt::restart_with_huge_pages(argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
