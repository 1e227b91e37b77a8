#include "march/warm_starts.hpp"

namespace egm::march {

void WarmStarts::start(int step, int face, const StepGeometries& geometry, bool turn, FilmProblem& pr) const {
  const std::size_t n = pr.h_m.size();
  if (theta_[step][face].size() == n) {
    pr.initial_theta = theta_[step][face];
    pr.initial_pressure_pa = p_[step][face];
  } else if (turn) {
    turned_guess(step, face, geometry, &pr.initial_theta, &pr.initial_pressure_pa);
  }
}

void WarmStarts::keep(int step, int face, const FilmSolution& S) {
  theta_[step][face] = S.theta;
  p_[step][face] = S.p_pa;
}

bool WarmStarts::turned_guess(int to, int g, const StepGeometries& geometry, std::vector<double>* theta,
                              std::vector<double>* p) const {
  const int nsteps = static_cast<int>(theta_.size());
  int from = -1;
  for (int s = to - 1; s >= 0 && from < 0; --s)
    if (!theta_[s][g].empty()) from = s;
  for (int s = to + 1; s < nsteps && from < 0; ++s)
    if (!theta_[s][g].empty()) from = s;
  if (from < 0) return false;
  const GapGrid& gt = *geometry.built(to).gg[g];
  const StructuredGrid& G = gt.grid;
  const std::vector<double>& ts = theta_[from][g];
  const std::vector<double>& ps = p_[from][g];
  if (ts.size() != static_cast<std::size_t>(G.cells()) || ps.size() != ts.size()) return false;
  const int shift = geometry.turn_cells(g, G, to - from);
  turned(ts, G, shift, theta);
  turned(ps, G, shift, p);
  return true;
}

}  // namespace egm::march
