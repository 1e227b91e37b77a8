#pragma once
// Output files: VTK for ParaView, PNG pictures, CSV. Only io code and the CLI
// write files (docs/architecture.md).
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"

namespace egm::io {

// One named per-cell field for each gear's grid (same order as the grids).
struct CellField {
  std::string name;
  std::vector<std::vector<double>> per_gear;
};

// Legacy-VTK unstructured grid of both gears' cells (quads in the bushing
// frame, z = 0) with the cell label ("patch", -1 = film) and the given fields.
// Throws std::runtime_error naming the path on failure.
void write_gap_vtk(const std::string& path, const std::vector<const GapGrid*>& grids,
                   const std::vector<CellField>& fields);

// PNG of both gear faces at the grids' shaft angle: film cells, tooth spaces,
// grooves, the bushing outline, T0/T1/T2 and the balance force point.
void write_geometry_png(const std::string& path, const Design& d, const GearPair& pair,
                        const std::vector<const GapGrid*>& grids);

// PNG map of a per-cell field over both gear faces (film cells only, others
// grey), with colour bar; values scaled by `scale` for display in `unit`.
void write_field_png(const std::string& path, const Design& d, const GearPair& pair,
                     const std::vector<const GapGrid*>& grids, const CellField& field,
                     const std::string& title, const std::string& unit, double scale);

// One map of write_field_pngs: its file and field, labelled as write_field_png's.
struct FieldMap {
  std::string path;
  const CellField* field = nullptr;
  std::string title, unit;
  double scale = 1.0;
};
// The maps of several fields over the same grids, each as write_field_png
// draws it. The cell under each pixel is located once for all of them (a
// frame transformation and a polar search in each gear's grid for each of the
// 0.94 M pixels of the plot box: most of a map's time).
void write_field_pngs(const Design& d, const GearPair& pair, const std::vector<const GapGrid*>& grids,
                      const std::vector<FieldMap>& maps);

}  // namespace egm::io

#include "egm/fixed_gap.hpp"

namespace egm::io {

// summary.json, fields.vtk, h.png, p.png of a fixed-gap evaluation into dir.
void write_fixed_gap_outputs(const std::string& dir, const Design& d, const OperatingCondition& op,
                             const BushingState& s, double phi_rad, const FixedGapResult& r);

}  // namespace egm::io

#include "egm/evaluate.hpp"

namespace egm::io {

// The operating condition as a JSON object text (pressures in bar gauge, rpm, C).
std::string operating_condition_json(const OperatingCondition& op);

// Outputs of a full evaluation into dir: summary.json, history.csv (every
// step), fields.vtk (end angle and period means), PNG maps of h, p, contact
// pressure and theta at the end angle and period-averaged. A failed one:
// summary.json (status, reason, no metrics) and history.csv only.
void write_evaluation_outputs(const std::string& dir, const Design& d, const OperatingCondition& op,
                              const ModelOptions& o, const Result& r);

// The JSON summary alone (also used by studies).
std::string evaluation_summary_json(const Design& d, const OperatingCondition& op, const ModelOptions& o,
                                    const Result& r);

}  // namespace egm::io
