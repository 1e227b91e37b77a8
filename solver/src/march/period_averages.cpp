#include "march/period_averages.hpp"

#include <limits>

namespace egm::march {

PeriodAverages::PeriodAverages(StepGeometries& geometry, bool thermal) : geometry_(geometry), thermal_(thermal) {
  const StepGeometry& end = geometry.at(geometry.steps() - 1);
  for (int g = 0; g < 2; ++g) {
    const int nc = end.gg[g]->grid.cells();
    for (auto* v : {&h_, &p_, &c_, &t_, &n_, &np_, &T_}) (*v)[g].assign(nc, 0.0);
  }
}

void PeriodAverages::add(int s, const GapEval& A, const ThermalSolution* T) {
  const int nsteps = geometry_.steps();
  for (int g = 0; g < 2; ++g) {
    const StructuredGrid& G = *A.problem[g].grid;
    const int back = geometry_.turn_cells(g, G, nsteps - 1 - s);  // to the end angle's cells
    for (int j = 0; j < G.n_eta; ++j) {
      const int je = ((j - back) % G.n_eta + G.n_eta) % G.n_eta;
      for (int i = 0; i < G.n_xi(); ++i) {
        const int c = G.index(i, j), ce = G.index(i, je);
        p_[g][ce] += A.film[g].p_pa[c];
        np_[g][ce] += 1;
        if (A.problem[g].cell_patch[c] != kFilmCell) continue;
        h_[g][ce] += A.problem[g].h_m[c];
        c_[g][ce] += A.contact_p[g][c];
        t_[g][ce] += A.film[g].theta.empty() ? 1.0 : A.film[g].theta[c];
        if (thermal_) T_[g][ce] += T[g].temperature_k[c];
        n_[g][ce] += 1;
      }
    }
  }
}

void PeriodAverages::finish(Result& res) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int g = 0; g < 2; ++g) {
    const std::size_t nc = h_[g].size();
    res.mean_h_m[g].assign(nc, nan);
    res.mean_contact_pa[g].assign(nc, nan);
    res.mean_theta[g].assign(nc, nan);
    res.mean_p_pa[g].assign(nc, nan);
    for (std::size_t c = 0; c < nc; ++c) {
      if (np_[g][c] > 0) res.mean_p_pa[g][c] = p_[g][c] / np_[g][c];
      if (n_[g][c] == 0) continue;
      res.mean_h_m[g][c] = h_[g][c] / n_[g][c];
      res.mean_contact_pa[g][c] = c_[g][c] / n_[g][c];
      res.mean_theta[g][c] = t_[g][c] / n_[g][c];
    }
    if (thermal_) {
      res.mean_temperature_k[g].assign(nc, nan);
      for (std::size_t c = 0; c < nc; ++c)
        if (n_[g][c] > 0) res.mean_temperature_k[g][c] = T_[g][c] / n_[g][c];
    }
  }
}

}  // namespace egm::march
