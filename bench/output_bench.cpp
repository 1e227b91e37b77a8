// The evaluation's pictures: Case 1B's two gap grids at the default
// resolution, mapped as `egmopt evaluate` maps them (ten 1400 x 900 PNGs of
// per-cell fields), drawn one call per map (each locating the cell under
// every pixel itself) and in one write_field_pngs call (locating them once).
// Files go to a temporary folder; wall time (the PNG writes are I/O).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "egm/design_io.hpp"
#include "egm/gap.hpp"
#include "egm/io.hpp"

namespace {

struct Maps {
  egm::Design d;
  egm::GearPair pair;
  egm::GapGrid g0, g1;
  std::vector<egm::io::CellField> fields;
  std::filesystem::path dir;
  Maps()
      : d(egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml")),
        pair(d.gears),
        g0(egm::build_gap_grid(d, pair, 0, 0.0, egm::GridOptions{})),
        g1(egm::build_gap_grid(d, pair, 1, 0.0, egm::GridOptions{})),
        dir(std::filesystem::temp_directory_path() / "egm_output_bench") {
    std::filesystem::create_directories(dir);
    // ten smooth fields of the cells' positions (the maps' colours vary as
    // a film's do, which is what the PNG compression sees)
    for (int f = 0; f < 10; ++f) {
      egm::io::CellField F{"f" + std::to_string(f), {}};
      for (const egm::GapGrid* gg : {&g0, &g1}) {
        std::vector<double> v(gg->grid.cells());
        for (int c = 0; c < gg->grid.cells(); ++c) {
          const egm::Vec2 p = gg->centre_bushing_m[c];
          v[c] = std::sin((f + 1) * 150 * p.x) * std::cos(200 * p.y);
        }
        F.per_gear.push_back(v);
      }
      fields.push_back(F);
    }
  }
  std::vector<const egm::GapGrid*> grids() const { return {&g0, &g1}; }
  std::string path(int f) const { return (dir / ("map" + std::to_string(f) + ".png")).string(); }
};

const Maps& maps() {
  static const Maps m;
  return m;
}

void BM_TenMapsOneCallEach(benchmark::State& st) {
  const Maps& m = maps();
  for (auto _ : st)
    for (int f = 0; f < 10; ++f) egm::io::write_field_png(m.path(f), m.d, m.pair, m.grids(), m.fields[f], "f", "-", 1.0);
}
BENCHMARK(BM_TenMapsOneCallEach)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TenMapsOneCall(benchmark::State& st) {
  const Maps& m = maps();
  std::vector<egm::io::FieldMap> list;
  for (int f = 0; f < 10; ++f) list.push_back({m.path(f), &m.fields[f], "f", "-"});
  for (auto _ : st) egm::io::write_field_pngs(m.d, m.pair, m.grids(), list);
}
BENCHMARK(BM_TenMapsOneCall)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
