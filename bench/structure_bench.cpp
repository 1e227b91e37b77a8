// Influence matrices of Case 1B (docs/model.md §9) at the default resolution:
// build time per phase, DOFs, panels, factor size and the process's peak RSS
// (getrusage); the RHS strategy (parallel single-RHS back-substitution vs
// blocked multi-RHS solves); the accuracy of the panel representation and of
// the default mesh against a refined one, for a realistic face + back load.
//   ./build/bench/structure_bench --benchmark_filter=Default
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <unistd.h>

#include "../solver/src/structure/fe.hpp"
#include "egm/design_io.hpp"
#include "egm/structure.hpp"

namespace {

egm::Design case_design(const char* name) {
  return egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/" + name + ".toml");
}

void report(benchmark::State& st, const egm::StructureSummary& s) {
  if (!s.ok) st.SkipWithError(s.message.c_str());
  st.counters["nodes"] = s.nodes;
  st.counters["elements"] = s.elements;
  st.counters["dofs"] = s.dofs;
  st.counters["face_panels"] = s.face_panels;
  st.counters["back_panels"] = s.back_panels;
  st.counters["mesh_s"] = s.mesh_time_s;
  st.counters["factor_s"] = s.factorization_time_s;
  st.counters["influence_s"] = s.influence_time_s;
  st.counters["total_s"] = s.wall_time_s;
  st.counters["factor_nnz"] = s.factor_nonzeros;
  st.counters["factor_MB"] = s.factor_memory_mb;
  st.counters["peak_rss_MB"] = egm::fe::peak_rss_mb();
}

// Full build, no cache: Case 1B bushing (face + back columns) and gear.
void BM_DefaultBushing(benchmark::State& st, const char* design) {
  const egm::Design d = case_design(design);
  egm::StructureOptions o;
  o.threads = static_cast<int>(st.range(0));
  egm::BushingInfluence b;
  for (auto _ : st) {
    b = egm::bushing_influence(d, o);
    benchmark::DoNotOptimize(b.K_face.data());
  }
  report(st, b.summary);
}
BENCHMARK_CAPTURE(BM_DefaultBushing, case1b, "case1b")->Arg(0)->Arg(1)->ArgName("threads")->Iterations(1)
    ->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_DefaultBushing, case2, "case2")->Arg(0)->ArgName("threads")->Iterations(1)
    ->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kSecond);

void BM_DefaultGear(benchmark::State& st) {
  const egm::Design d = case_design("case1b");
  egm::StructureOptions o;
  egm::GearInfluence g;
  for (auto _ : st) {
    g = egm::gear_influence(d, o);
    benchmark::DoNotOptimize(g.K_face.data());
  }
  report(st, g.summary);
}
BENCHMARK(BM_DefaultGear)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kSecond);

// The influence phase alone on one factor: rhs_block columns per CHOLMOD
// solve, blocks spread over `threads` (block 1 = parallel single-RHS
// back-substitution; block = all = one multi-RHS solve).
struct Factored {
  egm::fe::PanelModel pm;
  egm::fe::Cholesky chol;
  static Factored& get() {
    static std::unique_ptr<Factored> f;
    if (!f) {
      f = std::make_unique<Factored>();
      f->pm = egm::fe::bushing_model(case_design("case1b"), egm::StructureOptions{});
      const egm::fe::Assembly as = egm::fe::assemble(f->pm.mesh, f->pm.materials, egm::fe::ElementKind::IncompatibleModes,
                                                    f->pm.dofs, f->pm.prescribed);
      std::string err;
      if (!f->chol.factorize(as.K, &err)) throw std::runtime_error(err);
    }
    return *f;
  }
};

void BM_RhsStrategy(benchmark::State& st) {
  Factored& f = Factored::get();
  const int m = static_cast<int>(f.pm.F_face.cols());
  const int block = st.range(0) > 0 ? static_cast<int>(st.range(0)) : m;
  const int threads = static_cast<int>(st.range(1));
  const auto kernel = st.range(2) ? egm::fe::Cholesky::SolveKernel::Eigen : egm::fe::Cholesky::SolveKernel::Cholmod;
  for (auto _ : st) {
    double sum = 0;
    std::mutex mu;
    egm::fe::solve_columns(
        f.chol, f.pm.F_face, block, threads,
        [&](int, const Eigen::MatrixXd& X) {
          const double s = (f.pm.F_face.transpose() * X).sum();
          std::lock_guard<std::mutex> l(mu);
          sum += s;
        },
        kernel);
    benchmark::DoNotOptimize(sum);
  }
  st.counters["rhs"] = m;
  st.counters["block"] = block;
  // 4 flops per factor nonzero per right-hand side (forward + back)
  st.counters["GFlops"] = benchmark::Counter(4e-9 * f.chol.factor_nonzeros() * m, benchmark::Counter::kIsRate);
}
// kernel 0 = cholmod_solve (reference BLAS here), 1 = Eigen kernels on CHOLMOD's factor
BENCHMARK(BM_RhsStrategy)
    ->ArgsProduct({{1, 8, 32, 128, 0}, {1, 2}, {0, 1}})
    ->ArgNames({"block", "threads", "eigen"})
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// Realistic load: HP face pressure over the delivery side (-y) falling
// linearly to LP across 8 mm about the line of centres, plus +-10 % lobes of
// the 12 tooth spaces round the drive gear between root and tip, and the HP
// balance force p_HP A spread over the back's HP half.
struct Load {
  double p_hp = 200e5, p_lp = 1e5;
  double face(egm::Vec2 x) const {
    const double base = p_lp + (p_hp - p_lp) * std::clamp(0.5 - x.y / 8e-3, 0.0, 1.0);
    const double r = x.norm();
    if (r < 11.875e-3 || r > 17.5e-3) return base;  // Case 1B root and tip radii
    return base + 0.1 * (p_hp - p_lp) * std::cos(12 * std::atan2(x.y, x.x));
  }
};

// Panel representation at the default resolution: u = K_face p_bar + K_back p_back
// interpolated to the face nodes, against a direct FE solve of the full field.
void BM_DefaultPanelAccuracy(benchmark::State& st) {
  const egm::Design d = case_design("case1b");
  egm::StructureOptions o;
  const egm::BushingInfluence b = egm::bushing_influence(d, o);
  const egm::fe::PanelModel pm = egm::fe::bushing_model(d, o);
  const egm::fe::Assembly as = egm::fe::assemble(pm.mesh, pm.materials, egm::fe::ElementKind::IncompatibleModes,
                                                pm.dofs, pm.prescribed);
  egm::fe::Cholesky ch;
  std::string err;
  ch.factorize(as.K, &err);
  const Load L;
  double back_area = 0;
  for (int j = 0; j < b.back.panels(); ++j)
    if (b.back.centre_m[j].y < 0) back_area += b.back.area_m2[j];
  const double p_back = L.p_hp * d.bushing.balance.hp_area_m2 / back_area;
  auto back = [&](egm::Vec2 x) { return x.y < 0 ? p_back : 0.0; };
  double err_node = 0, rms = 0, umax = 0, err_panel = 0;
  for (auto _ : st) {
    Eigen::VectorXd f = egm::fe::pressure_load(pm.mesh, false, [&](egm::Vec2 q) { return L.face(q); }, 4, 4) +
                        egm::fe::pressure_load(pm.mesh, true, back, 4, 4);
    Eigen::MatrixXd x = pm.restrict_to_free(f);
    ch.solve(x);
    // panel averages of the pressures (midpoint rule, 8 x 8 per cell)
    auto panel_average = [&](const egm::PanelGrid& g, const std::vector<int>& cell_panel, auto&& p) {
      Eigen::VectorXd force = Eigen::VectorXd::Zero(g.panels());
      for (int c = 0; c < pm.mesh.cells(); ++c) {
        if (cell_panel[c] < 0) continue;
        const auto& q = pm.mesh.cell_nodes[c];
        for (int si = 0; si < 8; ++si)
          for (int sj = 0; sj < 8; ++sj) {
            const double xi = -1 + (2 * si + 1.0) / 8, eta = -1 + (2 * sj + 1.0) / 8;
            constexpr double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
            egm::Vec2 pos{0, 0}, dxi{0, 0}, deta{0, 0};
            for (int a = 0; a < 4; ++a) {
              const egm::Vec2 X = pm.mesh.plane_xy[q[a]];
              pos = pos + X * (0.25 * (1 + s[a][0] * xi) * (1 + s[a][1] * eta));
              dxi = dxi + X * (0.25 * s[a][0] * (1 + s[a][1] * eta));
              deta = deta + X * (0.25 * s[a][1] * (1 + s[a][0] * xi));
            }
            force[cell_panel[c]] += p(pos) * (dxi.x * deta.y - dxi.y * deta.x) * 4.0 / 64;
          }
      }
      for (int i = 0; i < g.panels(); ++i) force[i] /= g.area_m2[i];
      return force;
    };
    const Eigen::VectorXd pf = panel_average(b.face, pm.face_cell_panel, [&](egm::Vec2 q) { return L.face(q); });
    const Eigen::VectorXd pb = panel_average(b.back, pm.back_cell_panel, back);
    const Eigen::VectorXd u = b.K_face * pf + b.K_back * pb;
    err_panel = (u - pm.face_panel_average(x.col(0))).cwiseAbs().maxCoeff();
    int n = 0;
    umax = err_node = rms = 0;
    for (int p = 0; p < pm.mesh.plane_nodes(); ++p) {
      const int dz = pm.face_node_z_dof(p);
      if (dz < 0) continue;
      const double ur = x(dz, 0), uk = b.face.interpolate(u, pm.mesh.plane_xy[p]);
      umax = std::max(umax, std::abs(ur));
      err_node = std::max(err_node, std::abs(uk - ur));
      rms += (uk - ur) * (uk - ur);
      ++n;
    }
    rms = std::sqrt(rms / n);
  }
  st.counters["umax_um"] = umax * 1e6;
  st.counters["panel_err_um"] = err_panel * 1e6;
  st.counters["node_err_max_um"] = err_node * 1e6;
  st.counters["node_err_rms_um"] = rms * 1e6;
}
BENCHMARK(BM_DefaultPanelAccuracy)->Iterations(1)->Unit(benchmark::kSecond);

// Mesh convergence of the net face deflection under the realistic load:
// element size h and layers, 2 mm panels throughout (panel_cells = 2 mm / h);
// each run's panel values against the finest (h = 0.5 mm, 12 layers; slow:
// minutes on 2 cores).
void BM_MeshConvergence(benchmark::State& st) {
  const egm::Design d = case_design("case1b");
  const Load L;
  struct Run { double h; int layers; std::map<long, double> u; double umax = 0, seconds = 0; };
  std::vector<Run> runs = {{2e-3, 6, {}}, {1e-3, 6, {}}, {1e-3, 12, {}}, {0.5e-3, 6, {}}, {0.5e-3, 12, {}}};
  for (auto _ : st) {
    for (Run& r : runs) {
      egm::StructureOptions o;
      o.element_size_m = r.h;
      o.layers = r.layers;
      o.panel_cells = static_cast<int>(std::lround(2e-3 / r.h));
      const egm::BushingInfluence b = egm::bushing_influence(d, o);
      r.seconds = b.summary.wall_time_s;
      Eigen::VectorXd pf(b.face.panels()), pb(b.back.panels());
      for (int i = 0; i < b.face.panels(); ++i) pf[i] = L.face(b.face.centre_m[i]);
      double area = 0;
      for (int j = 0; j < b.back.panels(); ++j) area += b.back.centre_m[j].y < 0 ? b.back.area_m2[j] : 0;
      for (int j = 0; j < b.back.panels(); ++j)
        pb[j] = b.back.centre_m[j].y < 0 ? L.p_hp * d.bushing.balance.hp_area_m2 / area : 0;
      const Eigen::VectorXd u = b.K_face * pf + b.K_back * pb;
      r.umax = u.cwiseAbs().maxCoeff();
      for (int j = 0; j < b.face.ny; ++j)
        for (int i = 0; i < b.face.nx; ++i) {
          const int id = b.face.index[j * b.face.nx + i];
          const long key = std::lround((b.face.origin_m.x + (i + 0.5) * b.face.panel_size_m) * 1e4) * 100000 +
                           std::lround((b.face.origin_m.y + (j + 0.5) * b.face.panel_size_m) * 1e4);
          if (id >= 0) r.u[key] = u[id];
        }
    }
  }
  const Run& ref = runs.back();
  for (const Run& r : runs) {
    double e = 0;
    for (const auto& [k, v] : r.u)
      if (auto it = ref.u.find(k); it != ref.u.end()) e = std::max(e, std::abs(v - it->second));
    const std::string tag = "h" + std::to_string(static_cast<int>(std::lround(r.h * 1e4))) + "e-4_L" + std::to_string(r.layers);
    st.counters[tag + "_umax_um"] = r.umax * 1e6;
    st.counters[tag + "_maxdiff_um"] = e * 1e6;
    st.counters[tag + "_s"] = r.seconds;
  }
}
BENCHMARK(BM_MeshConvergence)->Iterations(1)->Unit(benchmark::kSecond);

// A cache hit: load of the default Case 1B bushing file.
void BM_CacheLoad(benchmark::State& st) {
  const egm::Design d = case_design("case1b");
  egm::StructureOptions o;
  o.cache_dir = (std::filesystem::temp_directory_path() / ("egm_structure_bench_" + std::to_string(::getpid()))).string();
  egm::bushing_influence(d, o);  // build and write
  egm::BushingInfluence b;
  for (auto _ : st) {
    b = egm::bushing_influence(d, o);
    benchmark::DoNotOptimize(b.K_face.data());
  }
  if (!b.summary.from_cache) st.SkipWithError("not loaded from the cache");
  st.counters["file_MB"] = std::filesystem::file_size(b.summary.cache_file) / 1048576.0;
  std::filesystem::remove_all(o.cache_dir);
}
BENCHMARK(BM_CacheLoad)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
