// Fuzz target: design files (egm::load_design_text, the text behind
// egm::load_design). A design that loads must also give a gap grid (the first
// thing every verb builds from it) without a crash; at a coarse resolution to
// keep each input fast. The design "lives" in a temporary folder holding a
// valid tsv.csv, so that model = "table" reaches the table reader too.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "egm/design_io.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("egm_design_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "tsv.csv") << "travel_angle_deg,p_norm\n0,0\n60,0\n300,1\n360,1\n";
    return d.string();
  }();
  static const bool cleanup = std::atexit([] { std::filesystem::remove_all(dir); }) == 0;
  (void)cleanup;
  static const std::string path = dir + "/design.toml";
  try {
    const egm::Design d = egm::load_design_text(egm_fuzz::text_of(data, size), path);
    const egm::GearPair pair(d.gears);
    egm::GridOptions coarse;
    coarse.cells_per_pitch = 4;
    coarse.radial_cells = 4;
    for (int gear = 0; gear < 2; ++gear) {
      const egm::GapGrid g = egm::build_gap_grid(d, pair, gear, 0.0, coarse);
      egm_fuzz::check(g.film_cells() >= 0, "negative film cell count");
    }
  } catch (const egm::InputError& e) {
    egm_fuzz::check_message(e, "/");  // names the design or its table (absolute paths)
  }
  return 0;
}
