#pragma once
// Elastic deformation in the gap (docs/model.md §2, §9): the bushing's and the
// gears' normal displacements from the pressures on their faces (and the
// balance pressures on the bushing's back) through the FE influence matrices
// (egm/structure.hpp), evaluated on each gear's gap-grid cells. Positive
// displacements open the gap: h = h_rigid + h_shape + u_bushing + u_gear.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "egm/anderson.hpp"
#include "egm/design.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "egm/structure.hpp"

namespace egm {

// Default cache folder for influence matrices: $EGMOPT_CACHE_DIR, else
// $XDG_CACHE_HOME/egmopt, else $HOME/.cache/egmopt.
std::string default_structure_cache_dir();

// The loads on the structure's panels (gauge pressure, Pa, relative to the
// case pressure): the mean over each panel of the pressure on it.
struct PanelLoads {
  Eigen::VectorXd bushing_face_pa;            // per bushing face panel
  Eigen::VectorXd bushing_back_pa;            // per bushing back panel (the balance areas)
  std::array<Eigen::VectorXd, 2> gear_face_pa;  // per gear face panel, drive and driven (gear frame)
};

class DeformationModel {
 public:
  // Builds (or loads from the cache) the bushing's and one gear's influence
  // matrices and, for an asymmetric machine, the solid bearing's. ok() false,
  // with summary messages, if the FE model failed.
  DeformationModel(const Design& d, const StructureOptions& o);
  bool ok() const { return bushing_.summary.ok && gear_.summary.ok && (!solid_ || solid_->summary.ok); }
  std::string report() const;
  const BushingInfluence& bushing() const { return bushing_; }
  const GearInfluence& gear() const { return gear_; }
  // The back panels' pressure per Pa of the HP and of the LP balance pressure
  // (region_panel_load or disk_panel_load, egm/structure.hpp).
  const Eigen::VectorXd& back_load_per_pa_hp() const { return back_load_pa_per_pa_hp_; }
  const Eigen::VectorXd& back_load_per_pa_lp() const { return back_load_pa_per_pa_lp_; }
  // The solid bearing of an asymmetric machine (docs/model.md §11): the
  // bushing's body (outline, bores, layers, materials) pressed on its cover,
  // i.e. its whole back face held in z (constraint "back_face"), with no
  // balance areas on its back. Null for a symmetric machine.
  const BushingInfluence* solid_bearing() const { return solid_ ? &*solid_ : nullptr; }
  // Gap B's displacement (m, + opens gap B) at every cell of both gears'
  // grids from gap B's cell pressures, on gap A's grids as gap B is solved
  // there (the solid bearing's face mirrors the bushing's): the solid
  // bearing's face from its face loads plus the gears' B faces from theirs.
  // The gear model holds the gear's mid-face plane (the symmetric machine's
  // symmetry), so each face deforms under its own face's loads; the
  // antisymmetric part of unequal A and B loads, in a real gear a bending of
  // the disc about that plane, is not modelled. Requires solid_bearing().
  void displacement_gap_b(const Design& d, const GearPair& pair, const std::array<const GapGrid*, 2>& grids,
                          const std::array<const std::vector<double>*, 2>& p_cells, const OperatingCondition& op,
                          std::array<std::vector<double>, 2>& u_m) const;

  // Displacement (m) at every cell of both gears' grids from the pressures of
  // every cell (Pa absolute: film cells their film pressure, patch cells their
  // patch pressure), as one interface of the machine sees them. The bushing's
  // part is relative to its FE support (LP side), added to the rigid plane.
  void displacement(const Design& d, const GearPair& pair, const std::array<const GapGrid*, 2>& grids,
                    const std::array<const std::vector<double>*, 2>& p_cells, const OperatingCondition& op,
                    std::array<std::vector<double>, 2>& u_m) const;
  // The panel loads displacement() applies, from the same cell pressures.
  PanelLoads panel_loads(const Design& d, const GearPair& pair, const std::array<const GapGrid*, 2>& grids,
                         const std::array<const std::vector<double>*, 2>& p_cells, const OperatingCondition& op) const;

  // Thermal displacement (m, positive opens the gap) at every film cell of
  // both gears' grids through the thermal influence matrices (K_thermal):
  // dT_bushing per bushing face panel, dT_gear[g] per gear face panel (gear
  // frame), the face temperature rises (K) above the solids' bulk, each
  // falling linearly into the solid over StructureOptions' thermal depth.
  void thermal_displacement(const std::array<const GapGrid*, 2>& grids,
                            const Eigen::VectorXd& dT_bushing, const std::array<Eigen::VectorXd, 2>& dT_gear,
                            std::array<std::vector<double>, 2>& u_m) const;
  // The same for gap B (requires solid_bearing()): dT_solid per solid-bearing
  // face panel, dT_gear[g] per gear face panel of the gears' B faces.
  void thermal_displacement_gap_b(const std::array<const GapGrid*, 2>& grids, const Eigen::VectorXd& dT_solid,
                                  const std::array<Eigen::VectorXd, 2>& dT_gear,
                                  std::array<std::vector<double>, 2>& u_m) const;

 private:
  BushingInfluence bushing_;
  GearInfluence gear_;
  std::optional<BushingInfluence> solid_;
  Eigen::VectorXd back_load_pa_per_pa_hp_, back_load_pa_per_pa_lp_;  // back panels inside the balance areas
};

}  // namespace egm
