#include "march/thermal_shape.hpp"

#include <algorithm>
#include <cmath>

namespace egm::march {

template <int N>
ThermalShape<N>::ThermalShape(const ModelOptions& o, int steps) : o_(o), uT_(steps) {
  if (!(o.deformation && o.thermal && o.thermal_deformation)) return;
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    qb_sum_[gap] = Eigen::VectorXd::Zero(bearing_face(gap).panels());
    dTb_[gap] = qb_sum_[gap];
  }
  for (int f = 0; f < kFaces<N>; ++f) dTg_[f] = Eigen::VectorXd::Zero(o.deformation->gear().face.panels());
}

template <int N>
const PanelGrid& ThermalShape<N>::bearing_face(int gap) const {
  return gap == 0 ? o_.deformation->bushing().face : o_.deformation->solid_bearing()->face;
}

// N = 4: gap B's films heat the solid bearing's face and the gears' B faces
// (faces 2, 3), as gap A's the block's and the A faces.
template <int N>
void ThermalShape<N>::add_heat(const StepEval<N>& E, int step, const Thermals& T, StepGeometries& geometry) {
  if (!enabled()) return;
  for (int f = 0; f < kFaces<N>; ++f) {
    const int g = f % 2, gap = f / 2;
    const PanelGrid& F = bearing_face(gap);
    const FilmProblem& pr = E.problem(f);
    const GapGrid& gg = *geometry.at(step).gg[g];
    const StructuredGrid& G = gg.grid;
    if (qg_sum_[f].size() != static_cast<std::size_t>(G.n_xi())) {
      qg_sum_[f].assign(G.n_xi(), 0.0);
      ag_sum_[f].assign(G.n_xi(), 0.0);
    }
    for (int c = 0; c < G.cells(); ++c) {
      const int pch = gg.cell_patch[c];
      const bool film = pch == kFilmCell;
      // gear material: film cells and those under the grooves (no film heat there)
      if (!film && !(pch >= 0 && gg.patches[pch].kind == PatchKind::Groove)) continue;
      const int i = c % G.n_xi();
      const double A = film ? pr.film_area(c) : G.area(i);
      ag_sum_[f][i] += A;
      if (!film) continue;
      if (std::isfinite(T[f].gear_heat_flux_w_per_m2[c])) qg_sum_[f][i] += T[f].gear_heat_flux_w_per_m2[c] * A;
      const int k = F.locate(gg.centre_bushing_m[c]);
      if (k >= 0 && std::isfinite(T[f].bushing_heat_flux_w_per_m2[c]))
        qb_sum_[gap][k] += T[f].bushing_heat_flux_w_per_m2[c] * A;
    }
  }
  ++heat_steps_;
}

template <int N>
double ThermalShape<N>::update(double relax, double bushing_conductance, double gear_conductance,
                               StepGeometries& geometry, Metrics* m, double* closure, bool apply) {
  if (closure) *closure = 0;
  if (!enabled() || heat_steps_ == 0) return 0;
  if (!apply) relax = 1;
  const double kb = bushing_conductance > 0 ? 1 / bushing_conductance : 0.0;
  const double kg = gear_conductance > 0 ? 1 / gear_conductance : 0.0;
  std::array<Eigen::VectorXd, kGaps<N>> nb = dTb_;
  std::array<Eigen::VectorXd, kFaces<N>> ng = dTg_;
  rises_from_heat(relax, kb, kg, geometry, nb, ng);
  const double change = displacements(nb, ng, geometry, closure, apply);
  if (!apply) return change;
  dTb_ = nb;
  dTg_ = ng;
  m->bushing_face_rise_max_k = dTb_[0].size() ? dTb_[0].maxCoeff() : 0.0;
  m->gear_face_rise_max_k = std::max(dTg_[0].size() ? dTg_[0].maxCoeff() : 0.0, dTg_[1].size() ? dTg_[1].maxCoeff() : 0.0);
  m->thermal_deformation_change_m = change;
  return change;
}

template <int N>
void ThermalShape<N>::rises_from_heat(double relax, double kb, double kg, StepGeometries& geometry,
                                      std::array<Eigen::VectorXd, kGaps<N>>& nb,
                                      std::array<Eigen::VectorXd, kFaces<N>>& ng) {
  const PanelGrid& Gp = o_.deformation->gear().face;
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    const PanelGrid& F = bearing_face(gap);
    for (int k = 0; k < F.panels(); ++k) {
      const double rise = qb_sum_[gap][k] / (F.area_m2[k] * heat_steps_) * kb;
      nb[gap][k] += relax * (rise - nb[gap][k]);
    }
    qb_sum_[gap].setZero();
  }
  for (int f = 0; f < kFaces<N>; ++f) {
    const StructuredGrid& G = geometry.at(0).gg[f % 2]->grid;
    std::vector<double> ring(G.n_xi(), 0.0);
    for (int i = 0; i < G.n_xi(); ++i)
      if (i < static_cast<int>(ag_sum_[f].size()) && ag_sum_[f][i] > 0) ring[i] = qg_sum_[f][i] / ag_sum_[f][i] * kg;
    for (int k = 0; k < Gp.panels(); ++k) {
      const double r = Gp.centre_m[k].norm();
      const auto it = std::upper_bound(G.xi_faces.begin(), G.xi_faces.end(), r);
      const int i = std::clamp(static_cast<int>(it - G.xi_faces.begin()) - 1, 0, G.n_xi() - 1);
      ng[f][k] += relax * (ring[i] - ng[f][k]);
    }
    qg_sum_[f].assign(qg_sum_[f].size(), 0.0);
    ag_sum_[f].assign(ag_sum_[f].size(), 0.0);
  }
  heat_steps_ = 0;
}

template <int N>
double ThermalShape<N>::displacements(const std::array<Eigen::VectorXd, kGaps<N>>& nb,
                                      const std::array<Eigen::VectorXd, kFaces<N>>& ng, StepGeometries& geometry,
                                      double* closure, bool apply) {
  double change = 0;
  for (int s = 0; s < geometry.steps(); ++s) {
    const StepGeometry& sg = geometry.at(s);
    for (int gap = 0; gap < kGaps<N>; ++gap) {
      std::array<std::vector<double>, 2> un;
      const std::array<const GapGrid*, 2> grids{sg.gg[0].get(), sg.gg[1].get()};
      if (gap == 0)
        o_.deformation->thermal_displacement(grids, nb[0], {ng[0], ng[1]}, un);
      else
        o_.deformation->thermal_displacement_gap_b(grids, nb[1], {ng[2], ng[3]}, un);
      for (int g = 0; g < 2; ++g) {
        std::vector<double>& cur = uT_[s][2 * gap + g];
        for (std::size_t c = 0; c < un[g].size(); ++c) {
          const double du = un[g][c] - (cur.empty() ? 0.0 : cur[c]);
          change = std::max(change, std::abs(du));
          if (closure && sg.gg[g]->cell_patch[c] == kFilmCell) *closure = std::max(*closure, -du);
        }
        if (apply) cur = std::move(un[g]);
      }
    }
  }
  return change;
}

template <int N>
std::array<std::vector<double>, kGaps<N>> ThermalShape<N>::bearing_rises() const {
  std::array<std::vector<double>, kGaps<N>> r;
  for (int gap = 0; gap < kGaps<N>; ++gap) r[gap].assign(dTb_[gap].begin(), dTb_[gap].end());
  return r;
}

template <int N>
std::array<std::vector<double>, kFaces<N>> ThermalShape<N>::gear_rises() const {
  std::array<std::vector<double>, kFaces<N>> r;
  for (int f = 0; f < kFaces<N>; ++f) r[f].assign(dTg_[f].begin(), dTg_[f].end());
  return r;
}

template class ThermalShape<3>;
template class ThermalShape<4>;

}  // namespace egm::march
