// The optimizer's evaluator on real evaluations: one batch of designs x
// operating conditions of the Case 3 water balance study, run with 1 and with
// 2 threads. Reports the wall time per batch, the evaluations per minute and
// (on the 2-thread run) the speed-up over the 1-thread run of the same batch.
//   ./build/bench/optimize_bench
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egmopt/design_space.hpp"
#include "egmopt/problem.hpp"
#include "egmopt/study.hpp"

namespace {

std::map<int, double> g_wall;  // threads -> seconds of the batch

void BM_EvaluatorBatch_Case3(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const egmopt::OptimizationStudy st =
      egmopt::read_optimization_study(std::string(EGM_SOURCE_DIR) + "/studies/case3_water_balance.toml");
  const egmopt::DesignSpace space(egm::load_design(st.design_path), st.variables);
  egm::ModelOptions mo;
  mo.thermal = st.model.thermal;
  std::vector<std::string> ck;
  for (const auto& c : st.conditions) ck.push_back(c.spec);
  // Four designs about the nominal (the first DMS poll), at both conditions: 8 evaluations.
  const std::vector<std::vector<double>> xs = {{1.0, 1.0}, {1.015, 1.0}, {0.985, 1.0}, {1.0, 1.0375}};
  for (auto _ : state) {
    egmopt::Evaluator ev(
        [&](const std::vector<double>& x, std::size_t c) {
          egmopt::EvalRecord r;
          const egm::Result res = egm::evaluate(space.apply(x), st.conditions[c].op, mo);
          r.ok = res.status == egm::EvalStatus::Converged;
          r.status = egm::to_string(res.status);
          return r;
        },
        ck, "bench", "", threads);
    const auto t0 = std::chrono::steady_clock::now();
    ev.evaluate(xs);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(s);
    g_wall[threads] = s;
    state.counters["evaluations"] = static_cast<double>(ev.runs());
    state.counters["evals_per_min"] = 60.0 * static_cast<double>(ev.runs()) / s;
    state.counters["busy_s"] = ev.busy_time_s();
    if (threads > 1 && g_wall.count(1)) state.counters["speedup"] = g_wall[1] / s;
  }
}
BENCHMARK(BM_EvaluatorBatch_Case3)->Arg(1)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
