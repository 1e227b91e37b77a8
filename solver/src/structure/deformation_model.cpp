// The gap's elastic deformation through the FE influence matrices (egm/ehd.hpp,
// docs/model.md §2, §9).
#include "egm/ehd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace egm {

namespace {
// The cell of a gear grid under a gear-frame point, or -1 outside the annulus.
int cell_at(const GapGrid& gg, Vec2 q) {
  const StructuredGrid& G = gg.grid;
  const double r = q.norm();
  if (r < G.xi_faces.front() || r >= G.xi_faces.back()) return -1;
  const double t = wrap_2pi(std::atan2(q.y, q.x));
  const int j = std::min(G.n_eta - 1, static_cast<int>(t / G.d_eta()));
  const auto it = std::upper_bound(G.xi_faces.begin(), G.xi_faces.end(), r);
  const int i = std::clamp(static_cast<int>(it - G.xi_faces.begin()) - 1, 0, G.n_xi() - 1);
  return G.index(i, j);
}
// A gear grid's film cells' displacement from panel displacements: the
// bushing's at the cell's bushing-frame centre plus the gear's at its
// gear-frame centre (0 off the film).
void cell_displacement(const GapGrid& gg, const PanelGrid& F, const Eigen::VectorXd& ub, const PanelGrid& Gp,
                       const Eigen::VectorXd& ug, std::vector<double>& u) {
  const StructuredGrid& G = gg.grid;
  u.assign(G.cells(), 0.0);
  for (int j = 0; j < G.n_eta; ++j)
    for (int i = 0; i < G.n_xi(); ++i) {
      const int c = G.index(i, j);
      if (gg.cell_patch[c] != GapGrid::kFilm) continue;
      const double r = G.xi_c(i), t = G.eta_c(j);
      u[c] = F.interpolate(ub, gg.centre_bushing_m[c]) + Gp.interpolate(ug, {r * std::cos(t), r * std::sin(t)});
    }
}
// A gap's thermal displacement: its bearing's face (the block's or the solid
// bearing's) and both gears' faces, from their face temperature rises.
void gap_thermal_displacement(const std::array<const GapGrid*, 2>& grids, const BushingInfluence& bearing,
                              const GearInfluence& gear, const Eigen::VectorXd& dT_bearing,
                              const std::array<Eigen::VectorXd, 2>& dT_gear, std::array<std::vector<double>, 2>& u) {
  const Eigen::VectorXd ub = bearing.K_thermal * dT_bearing;
  for (int g = 0; g < 2; ++g) {
    const Eigen::VectorXd ug = gear.K_thermal * dT_gear[g];
    cell_displacement(*grids[g], bearing.face, ub, gear.face, ug, u[g]);
  }
}
}  // namespace

DeformationModel::DeformationModel(const Design& d, const StructureOptions& o)
    : bushing_(bushing_influence(d, o)), gear_(gear_influence(d, o)) {
  if (d.asymmetric()) {
    Design solid = d;
    solid.bushing.constraint = "back_face";
    solid_ = bushing_influence(solid, o);
  }
  const Balance& bal = d.bushing.balance;
  const PanelGrid& B = bushing_.back;
  if (!bal.hp_region_m.pts.empty()) {  // the seal-bounded regions, exactly
    back_load_pa_per_pa_hp_ = region_panel_load(B, bal.hp_region_m);
    back_load_pa_per_pa_lp_ = bal.lp_region_m.pts.empty() ? disk_panel_load(B, bal.lp_area_m2, bal.lp_point_m)
                                                           : region_panel_load(B, bal.lp_region_m);
    return;
  }
  // The balance areas as an area and its force point (docs/model.md §11):
  // disks of that area about their points, over the back panels.
  back_load_pa_per_pa_hp_ = Eigen::VectorXd::Zero(B.panels());
  back_load_pa_per_pa_lp_ = Eigen::VectorXd::Zero(B.panels());
  for (int k = 0; k < B.panels(); ++k) {
    const double rh = std::sqrt(bal.hp_area_m2 / kPi), rl = std::sqrt(bal.lp_area_m2 / kPi);
    if ((B.centre_m[k] - bal.hp_point_m).norm() <= rh) back_load_pa_per_pa_hp_[k] = 1;
    else if (bal.lp_area_m2 > 0 && (B.centre_m[k] - bal.lp_point_m).norm() <= rl) back_load_pa_per_pa_lp_[k] = 1;
  }
  // scale so that the loaded panel areas equal A and A_LP exactly
  auto scale = [&](Eigen::VectorXd& v, double area) {
    double a = 0;
    for (int k = 0; k < B.panels(); ++k) a += v[k] * B.area_m2[k];
    if (a > 0) v *= area / a;
  };
  scale(back_load_pa_per_pa_hp_, bal.hp_area_m2);
  scale(back_load_pa_per_pa_lp_, bal.lp_area_m2);
}

std::string DeformationModel::report() const {
  return "bushing: " + bushing_.summary.BriefReport() + "; gear: " + gear_.summary.BriefReport() +
         (solid_ ? "; solid bearing: " + solid_->summary.BriefReport() : std::string());
}

PanelLoads DeformationModel::panel_loads(const Design& d, const GearPair& pair,
                                         const std::array<const GapGrid*, 2>& grids,
                                         const std::array<const std::vector<double>*, 2>& p_cells,
                                         const OperatingCondition& op) const {
  constexpr int kSub = 3;  // sample points per panel side
  const double pc = op.case_pressure_pa;
  PanelLoads L;
  // Bushing face: mean gauge pressure over each face panel.
  const PanelGrid& F = bushing_.face;
  Eigen::VectorXd& pf = L.bushing_face_pa;
  pf = Eigen::VectorXd::Zero(F.panels());
  for (int k = 0; k < F.panels(); ++k) {
    double sum = 0;
    int n = 0;
    for (int a = 0; a < kSub; ++a)
      for (int b = 0; b < kSub; ++b) {
        const Vec2 pb = F.centre_m[k] + Vec2{(a + 0.5) / kSub - 0.5, (b + 0.5) / kSub - 0.5} * F.panel_size_m;
        double p = pc;
        bool found = false;
        for (int g = 0; g < 2 && !found; ++g) {  // a film cell of either gear first
          const int c = cell_at(*grids[g], pair.to_gear(g, grids[g]->phi_rad, pb));
          if (c >= 0 && grids[g]->cell_patch[c] == GapGrid::kFilm) { p = (*p_cells[g])[c]; found = true; }
        }
        for (int g = 0; g < 2 && !found; ++g) {  // else a tooth space or groove cell
          const int c = cell_at(*grids[g], pair.to_gear(g, grids[g]->phi_rad, pb));
          if (c >= 0) { p = (*p_cells[g])[c]; found = true; }
        }
        if (!found)
          for (std::size_t q = 0; q < d.bushing.grooves.size(); ++q)
            if (d.bushing.grooves[q].polygon_m.contains(pb)) {
              p = d.bushing.grooves[q].kind == GrooveKind::HP ? op.outlet_pressure_pa : op.inlet_pressure_pa;
              break;
            }
        sum += p - pc;
        ++n;
      }
    pf[k] = sum / n;
  }
  L.bushing_back_pa = back_load_pa_per_pa_hp_ * (op.outlet_pressure_pa - pc) +
                      back_load_pa_per_pa_lp_ * (op.inlet_pressure_pa - pc);
  // Gears: film pressure on their own material cells (gear frame).
  const PanelGrid& Gp = gear_.face;
  for (int g = 0; g < 2; ++g) {
    const GapGrid& gg = *grids[g];
    Eigen::VectorXd& pg = L.gear_face_pa[g];
    pg = Eigen::VectorXd::Zero(Gp.panels());
    for (int k = 0; k < Gp.panels(); ++k) {
      double sum = 0;
      for (int a = 0; a < kSub; ++a)
        for (int b = 0; b < kSub; ++b) {
          const Vec2 q = Gp.centre_m[k] + Vec2{(a + 0.5) / kSub - 0.5, (b + 0.5) / kSub - 0.5} * Gp.panel_size_m;
          const int c = cell_at(gg, q);
          if (c >= 0 && gg.cell_patch[c] == GapGrid::kFilm) sum += (*p_cells[g])[c] - pc;
          else if (c >= 0 && gg.cell_patch[c] >= 0 && grids[g]->patches[gg.cell_patch[c]].kind == PatchKind::Groove)
            sum += (*p_cells[g])[c] - pc;  // gear material under a groove
        }
      pg[k] = sum / (kSub * kSub);
    }
  }
  return L;
}

void DeformationModel::displacement(const Design& d, const GearPair& pair, const std::array<const GapGrid*, 2>& grids,
                                    const std::array<const std::vector<double>*, 2>& p_cells,
                                    const OperatingCondition& op, std::array<std::vector<double>, 2>& u) const {
  const PanelLoads L = panel_loads(d, pair, grids, p_cells, op);
  // The bushing's deformation relative to its support (the LP-side
  // constraint of the FE model, seed §3.3) adds to the rigid plane (h0, h1,
  // h2), as in the seed's Eq. 2.19.
  const Eigen::VectorXd ub = bushing_.K_face * L.bushing_face_pa + bushing_.K_back * L.bushing_back_pa;
  for (int g = 0; g < 2; ++g) {
    const Eigen::VectorXd ug = gear_.K_face * L.gear_face_pa[g];
    cell_displacement(*grids[g], bushing_.face, ub, gear_.face, ug, u[g]);
  }
}

void DeformationModel::displacement_gap_b(const Design& d, const GearPair& pair,
                                          const std::array<const GapGrid*, 2>& grids,
                                          const std::array<const std::vector<double>*, 2>& p_cells,
                                          const OperatingCondition& op, std::array<std::vector<double>, 2>& u) const {
  if (!solid_) throw std::logic_error("displacement_gap_b: a symmetric machine has no solid bearing");
  if (solid_->face.panels() != bushing_.face.panels())
    throw std::logic_error("displacement_gap_b: the solid bearing's face panels are not the bushing's");
  // the same panel loads as gap A's: the solid bearing's face is the
  // bushing's mirror image (its grooves too), so its face panels are the
  // bushing's; the loads on the bushing's back do not apply (held there)
  const PanelLoads L = panel_loads(d, pair, grids, p_cells, op);
  const Eigen::VectorXd ub = solid_->K_face * L.bushing_face_pa;
  for (int g = 0; g < 2; ++g) {
    const Eigen::VectorXd ug = gear_.K_face * L.gear_face_pa[g];
    cell_displacement(*grids[g], solid_->face, ub, gear_.face, ug, u[g]);
  }
}

void DeformationModel::thermal_displacement(const std::array<const GapGrid*, 2>& grids,
                                            const Eigen::VectorXd& dT_bushing,
                                            const std::array<Eigen::VectorXd, 2>& dT_gear,
                                            std::array<std::vector<double>, 2>& u) const {
  gap_thermal_displacement(grids, bushing_, gear_, dT_bushing, dT_gear, u);
}

void DeformationModel::thermal_displacement_gap_b(const std::array<const GapGrid*, 2>& grids,
                                                  const Eigen::VectorXd& dT_solid,
                                                  const std::array<Eigen::VectorXd, 2>& dT_gear,
                                                  std::array<std::vector<double>, 2>& u) const {
  if (!solid_) throw std::logic_error("thermal_displacement_gap_b: a symmetric machine has no solid bearing");
  gap_thermal_displacement(grids, *solid_, gear_, dT_solid, dT_gear, u);
}

}  // namespace egm
