#include "march/deformation_state.hpp"

#include <algorithm>
#include <cmath>

namespace egm::march {

namespace {
// differences kept by the Anderson acceleration of the EHD update
constexpr int kEhdAndersonDepth = 5;
// largest Anderson update, in multiples of the residual's max norm
constexpr double kEhdMaxExtrapolation = 10.0;
}  // namespace

template <int N>
DeformationState<N>::DeformationState(int steps, double relaxation)
    : u_(steps), history_(steps, AndersonAccelerator(kEhdAndersonDepth, relaxation, kEhdMaxExtrapolation)), good_(steps) {}

template <int N>
double DeformationState<N>::relax_towards(int step, const Faces& un, double relax, bool apply) {
  double change = 0;
  for (int g = 0; g < kFaces<N>; ++g) {
    if (u_[step][g].size() != un[g].size()) u_[step][g].assign(un[g].size(), 0.0);
    for (std::size_t c = 0; c < un[g].size(); ++c) {
      const double du = un[g][c] - u_[step][g][c];
      change = std::max(change, std::abs(du));
      if (apply) u_[step][g][c] += relax * du;
    }
  }
  return change;
}

// The relaxed fixed point alone converged at 0.82 per iteration on Case 1B at
// 160 bar (a bending mode of gain ~+0.7) and stalled at 2-40 nm where a thin
// corner's stiff local mode wants a small factor: one factor cannot serve
// both, the multi-secant update can.
template <int N>
void DeformationState<N>::accelerate(int step, const Faces& un) {
  good_[step] = u_[step];  // the last deformation whose evaluation succeeded
  std::size_t n = 0;
  for (int g = 0; g < kFaces<N>; ++g) {
    if (u_[step][g].size() != un[g].size()) u_[step][g].assign(un[g].size(), 0.0);
    n += un[g].size();
  }
  Eigen::VectorXd x(static_cast<Eigen::Index>(n)), f(static_cast<Eigen::Index>(n));
  Eigen::Index k = 0;
  for (int g = 0; g < kFaces<N>; ++g)
    for (std::size_t c = 0; c < un[g].size(); ++c, ++k) {
      x[k] = u_[step][g][c];
      f[k] = un[g][c] - u_[step][g][c];
    }
  const Eigen::VectorXd next = history_[step].next(x, f);
  k = 0;
  for (int g = 0; g < kFaces<N>; ++g)
    for (double& v : u_[step][g]) v = next[k++];
}

template <int N>
void DeformationState<N>::undo_update(int step) {
  if (!good_[step][0].empty()) u_[step] = good_[step];
}

template <int N>
bool DeformationState<N>::retreat(int step) {
  if (good_[step][0].empty()) return false;
  for (int g = 0; g < kFaces<N>; ++g)
    for (std::size_t c = 0; c < u_[step][g].size(); ++c) u_[step][g][c] = 0.5 * (u_[step][g][c] + good_[step][g][c]);
  history_[step].reset();
  return true;
}

template <int N>
void DeformationState<N>::reset_acceleration(int step) {
  history_[step].reset();
  for (auto& v : good_[step]) v.clear();
}

template <int N>
void DeformationState<N>::copy(int to, int from, StepGeometries& geometry) {
  for (int f = 0; f < kFaces<N>; ++f) {
    const int g = f % 2;  // (gap B's faces on gap A's grids)
    const GapGrid& gt = *geometry.at(to).gg[g];
    const GapGrid& gf = *geometry.at(from).gg[g];
    const StructuredGrid& G = gt.grid;
    const std::vector<double>& src = u_[from][f];
    if (src.size() != static_cast<std::size_t>(G.cells())) continue;
    const int shift = geometry.turn_cells(g, G, to - from);
    std::vector<double>& dst = u_[to][f];
    dst.assign(G.cells(), 0.0);
    for (int j = 0; j < G.n_eta; ++j)
      for (int i = 0; i < G.n_xi(); ++i) {
        const int jn = ((j - shift) % G.n_eta + G.n_eta) % G.n_eta;
        if (gt.cell_patch[G.index(i, jn)] != kFilmCell) continue;
        int js = j;
        for (int k = 1; gf.cell_patch[G.index(i, js)] != kFilmCell && k < G.n_eta; ++k) {
          const int a = ((j + k) % G.n_eta + G.n_eta) % G.n_eta, b = ((j - k) % G.n_eta + G.n_eta) % G.n_eta;
          js = gf.cell_patch[G.index(i, a)] == kFilmCell ? a : b;
          if (gf.cell_patch[G.index(i, js)] != kFilmCell) js = j;
          else break;
        }
        dst[G.index(i, jn)] = src[G.index(i, js)];
      }
  }
}

template class DeformationState<3>;
template class DeformationState<4>;

}  // namespace egm::march
