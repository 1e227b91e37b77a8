#pragma once
// `egmopt sweep STUDY`: grids and sequences of operating conditions or gaps
// run on a design. A study file names the design it starts from (never copies
// it). Finished points are logged as they complete (results.jsonl in the
// output folder), failed ones with their reason; a stopped sweep resumes from
// the log without redoing finished work.
#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "egm/design.hpp"
#include "egm/evaluate.hpp"
#include "egm/names.hpp"

namespace egmopt {

// The kinds of sweep study ([study] kind).
enum class SweepKind { LoadSupport, OperatingPoints, Sequence };
inline constexpr std::array<egm::Named<SweepKind>, 3> kSweepKinds{{{"load_support", SweepKind::LoadSupport},
                                                                    {"operating_points", SweepKind::OperatingPoints},
                                                                    {"sequence", SweepKind::Sequence}}};

// A study file (studies/*.toml), validated, SI units.
struct SweepStudy {
  std::string kind;  // a name of kSweepKinds
  std::string name, design_path, out_dir;  // design_path relative to the study file's folder
  // kind "operating_points": full evaluations over pressures x speeds x models
  std::vector<double> pressures_bar, speeds_rpm;
  std::vector<std::string> models;  // "mixed", "full_film"
  std::string cavitation = "jfo";
  bool deformation = false;  // operating_points: couple the bushing's and gears' elastic deformation (FE influence matrices)
  egm::OperatingCondition op;
  // kind "load_support": `points` log-spaced uniform gaps x roughnesses at one shaft angle
  double gap_min_m = 0, gap_max_m = 0, angle_rad = 0;
  int points = 0;
  std::vector<double> rq_m;
  // kind "sequence" (seed §7.2): legs of outlet pressures marched in order,
  // each condition starting from the previous one's final state.
  struct Leg {
    std::string name;
    double speed_rad_per_s = 0;
    double inlet_pressure_pa = 0;                 // absolute
    std::vector<double> outlet_pressures_pa;      // absolute, in marching order
    double initial_gap_m = 0;                     // uniform start of the leg's first condition
    std::optional<double> friction_coefficient;   // overrides the design's [bushing.friction]
    std::optional<double> breakaway_velocity_m_per_s;
    std::string friction_where;                   // "file:line: key" of an override, for errors
    std::optional<double> lp_area_m2;             // overrides the design's LP balance area
    // LP-area ("nose") pressure per condition, percent from inlet to outlet
    // (Balance::lp_pressure_fraction); empty = the design's; one value = all
    std::vector<double> nose_pressure_percent;
    std::string lp_area_where;
  };
  std::vector<Leg> legs;
  bool carry_state = true;                        // false: every condition from the leg's uniform start gap
  std::string march = "transient";                // "transient" (plain march in time, no settling) | "periodic"
  int steps_per_period = 16, max_periods = 40;
  double periodic_tolerance = 2e-3;
  bool thermal = false;  // sequence: [model] thermal (default off); operating_points: [sweep] thermal (default on)
};

// Reads and checks a study file (not the design it names); throws
// egm::InputError with the one-line "file:line: key: expected ..." message.
SweepStudy read_sweep_study(const std::string& path);
// The same from the file's text; path names it in messages and anchors the
// relative design and output paths. read_sweep_study reads the file (at most
// 16 MiB) and calls this.
SweepStudy read_sweep_study_text(std::string_view toml_text, const std::string& path);

// The evaluation options of a sequence study's conditions; `carried` is the
// previous condition's final state (absent: the leg's uniform start gap).
egm::ModelOptions sequence_options(const SweepStudy& st, const SweepStudy::Leg& leg,
                                   const std::optional<egm::BushingState>& carried);
// The design a leg runs (the base with the leg's friction and LP-area
// overrides); throws egm::InputError if a leg overrides friction on a design
// without [bushing.friction] or makes HP + LP balance areas exceed the face.
egm::Design sequence_design(const egm::Design& base, const SweepStudy::Leg& leg);
// One leg marched in order: result k starts from result k-1's final state
// (Result::snapshot_state) when st.carry_state. A failed condition ends the
// leg (nothing to carry on): the results stop there.
std::vector<egm::Result> run_sequence_leg(const SweepStudy& st, const SweepStudy::Leg& leg, const egm::Design& design);

struct SweepArgs {
  std::string study;
  bool quiet = false;
  int threads = 0;  // 0 = all cores
};

// Returns 0 if every point succeeded, 1 if some failed (recorded), throws
// egm::InputError on a bad study file.
int run_sweep(const SweepArgs& a, std::ostream& out);

}  // namespace egmopt
