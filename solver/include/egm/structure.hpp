#pragma once
// Elastic deformation of the bushing and the gears normal to the gap through
// influence matrices (docs/model.md §9, seed §2.2.5, §3.3), built once per
// geometry/material/constraint by a linear-elastic 3D finite-element model
// and cached on disk.
//
// Sign convention: displacements are along +z of the bushing frame for the
// bushing (away from the gears, opening the gap) and along the outward normal
// of the gear's lateral face (away from the bushing, opening the gap) for the
// gears: a positive displacement always opens the gap.
//
// The model (solver/src/structure/): the 2D footprint -- bushing: outline
// minus the two bores (radius bore_radius at (0,0) and (d,0)); gear:
// Gear::outline_polygon, shaft region included -- on a square grid of
// element_size_m, body-fitted by one buffer layer of quadrilaterals onto the
// true boundary, extruded through the thickness (bushing: `layers`, plus the
// face layer's own; gear: half the face width). 8-node hexahedra with
// Wilson-Taylor incompatible modes (the plain trilinear brick locks in
// bending), isotropic per layer. Supports (docs/model.md §9): bushing
// "lp_side": back face (z = t) held in z on the LP half y >= 0 (y <= 0 for a
// clockwise drive gear); "back_face": the whole back face held in z; gear:
// mid-face plane held in z (symmetry). Plus the minimal in-plane constraints
// that remove rigid motion (no reaction: every load is along z).
// Panel loads are the consistent nodal loads of a unit pressure on the
// panel; a panel's displacement is the area average over it, so
// A_i K(i, j) = A_j K(j, i) (Maxwell-Betti) holds to rounding.
#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/types.hpp"

namespace egm {

struct StructureOptions {
  double element_size_m = 1.0e-3;   // in-plane size of the (voxel) hexahedra
  int layers = 6;                   // elements through the bushing thickness (and gear half width)
  int panel_cells = 2;              // face panel = panel_cells x panel_cells element faces
  std::string cache_dir;            // "" = no cache
  int threads = 0;                  // 0 = TBB default
  // Ratio of successive layer thicknesses from the face (gap side) towards
  // the back / mid-face (1 = uniform; > 1 = finer at the face). With a face
  // layer (Case 2) the layer itself gets max(2, ceil(layers t_face / t))
  // uniform layers and the body `layers` graded ones.
  double layer_growth = 1.0;
  // The gears' in-plane element size is at most module / gear_cells_per_module
  // (thin tips: at 1 mm a 2.5 mm-module tooth loses ~10 % of its area), rounded
  // so the panels (element_size_m * panel_cells) stay whole numbers of cells.
  // 0 = use element_size_m.
  int gear_cells_per_module = 5;
  // Right-hand sides per CHOLMOD solve (blocked multi-RHS back-substitution);
  // the blocks run in parallel over the TBB threads. Does not change the result.
  int rhs_block = 32;
  // Thermal influence (K_thermal): a face temperature rise falls linearly to
  // zero at this depth below the face (m); NaN = the design's: the bushing's
  // thickness (linear to its back, at the case temperature) and the gear's
  // module -- the conduction lengths of the lumped solid law of
  // egm/thermal.hpp (ThermalOptions), so the profile is that law's.
  double bushing_thermal_depth_m = std::numeric_limits<double>::quiet_NaN();
  double gear_thermal_depth_m = std::numeric_limits<double>::quiet_NaN();
  bool IsValid(std::string* error) const;
};

struct StructureSummary {
  bool ok = false;
  std::string message;
  bool from_cache = false;
  int nodes = 0, elements = 0, dofs = 0, face_panels = 0, back_panels = 0;
  // mesh_time_s covers the mesh, the supports and panels, and the
  // assembly; influence_time_s the solves for all columns.
  double mesh_time_s = 0, factorization_time_s = 0, influence_time_s = 0,
         wall_time_s = 0;
  double peak_memory_mb = 0;        // factor + matrices, estimated or measured
  // peak_memory_mb is measured: the process's peak resident set size
  // (getrusage) at the end of the build, so it includes whatever the process
  // held before. factor_memory_mb estimates the Cholesky factor alone.
  double factor_nonzeros = 0, factor_memory_mb = 0;
  std::string cache_file;           // the file read or written ("" without a cache)
  std::string BriefReport() const;
};

// Panels: a structured x-y grid of square panels of size `panel_size_m`,
// origin `origin_m`, nx x ny; panel (i, j) index = j * nx + i; only panels
// inside the solid footprint are active (`index` maps grid slot -> panel id or -1).
// A panel is the set of face cells whose centroid lies in its slot (slot
// edges fall on element edges, at multiples of the panel size from the
// frame origin); centre_m is its area centroid. Gear panels cover the
// lateral face r >= bore radius only.
struct PanelGrid {
  Vec2 origin_m;
  double panel_size_m = 0;
  int nx = 0, ny = 0;
  std::vector<int> index;           // nx * ny, -1 where no panel
  std::vector<Vec2> centre_m;       // per panel
  std::vector<double> area_m2;      // per panel (active part)
  int panels() const { return static_cast<int>(centre_m.size()); }
  int locate(Vec2 p) const;         // panel id containing p, or -1
  // Value at p from per-panel values (panel averages, e.g. K_face * p):
  // bilinear in p's slot between values at the slot's four corners, each a
  // moving-least-squares linear fit through the active panels' centres
  // within 2 panel sizes (Wendland C2 weight). Exact for a linear field,
  // continuous, and extrapolating linearly at the edges of the face (where
  // plain bilinear interpolation between panel centres falls back to a
  // constant and loses an order); the nearest active panel if fewer than 3
  // panels are in reach. NaN if values.size() != panels().
  double interpolate(const Eigen::VectorXd& values, Vec2 p) const;
  // The same as a stencil: interpolate(v, p) = sum_k w[k] v[ids[k]] (ids may
  // repeat). For a fixed film grid, build a sparse interpolation matrix once.
  void interpolation_weights(Vec2 p, std::vector<int>* ids, std::vector<double>* w) const;
  // Precomputes the corner fits (done by bushing_influence / gear_influence;
  // without it interpolate() fits at p itself, ~50x slower).
  void prepare_interpolation();
  std::vector<int> corner_start;    // (nx + 1) (ny + 1) + 1 offsets into corner_id / corner_w, or empty
  std::vector<int> corner_id;
  std::vector<double> corner_w;
};

// The back panels' load of a balance area, in Pa per Pa behind its seal.
// Of a region (Balance::hp_region_m): each panel's share of the region (its
// slot clipped by the polygon) over the panel's area, a sliver in a slot
// without a panel (the mesh's edge) to the nearest panel; so sum over the
// panels of load x area is the region's area. Of an area A about a point
// (no region drawn): the panels whose centres lie in the disk of area A,
// scaled so that their area is A.
Eigen::VectorXd region_panel_load(const PanelGrid& back, const Polygon& region);
Eigen::VectorXd disk_panel_load(const PanelGrid& back, double area_m2, Vec2 point_m);

// Bushing, in the bushing frame. Face = the gap side (z = 0), back = z = t.
struct BushingInfluence {
  PanelGrid face, back;
  Eigen::MatrixXd K_face;           // face panel displacement (m) per unit pressure (Pa) on face panel j
  Eigen::MatrixXd K_back;           // face panel displacement per unit pressure on back panel j (pushing towards the gears)
  Eigen::MatrixXd K_thermal;        // face panel displacement per K of face temperature rise on face panel j (depth profile: StructureOptions)
  StructureSummary summary;
};

// One gear (both are identical), in the gear frame, with mid-face symmetry.
struct GearInfluence {
  PanelGrid face;
  Eigen::MatrixXd K_face;           // face panel displacement per unit pressure on face panel j
  Eigen::MatrixXd K_thermal;        // face panel displacement per K of face temperature rise on face panel j
  StructureSummary summary;
};

// Build (or load from options.cache_dir) the influence matrices. A cache file
// is keyed by a hash of everything the matrices depend on; a stale or
// damaged file is never used: it is rebuilt and overwritten.
BushingInfluence bushing_influence(const Design& d, const StructureOptions& o);
GearInfluence gear_influence(const Design& d, const StructureOptions& o);

}  // namespace egm
