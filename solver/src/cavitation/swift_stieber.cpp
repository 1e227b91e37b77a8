// Swift-Stieber cavitation (docs/model.md §5): see swift_stieber.hpp.
#include "cavitation/swift_stieber.hpp"

#include <string>

#include "film/stopwatch.hpp"

namespace egm::cavitation {

using film::Clock;
using film::seconds_since;

FilmSolution solve_swift_stieber(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                                 const std::vector<std::vector<double>>* gap_modes) {
  const auto t0 = Clock::now();
  FilmProblem q = pr;
  const int np = static_cast<int>(pr.patch_pressure_pa.size());
  q.patch_pressure_pa.push_back(pr.fluid.cavitation_pressure_pa);  // the clamp patch
  FilmOptions oi = o;
  oi.cavitation = CavitationModel::None;
  FilmSolution S;
  int rounds = 0;
  for (; rounds < o.max_clamp_iterations; ++rounds) {
    S = solve_film(q, oi, modes, gap_modes);
    if (S.p_pa.empty() || S.patch_mass_flow_kg_per_s.empty()) break;
    int added = 0;
    for (int c = 0; c < q.grid->cells(); ++c)
      if (q.cell_patch[c] == kFilmCell && S.p_pa[c] < pr.fluid.cavitation_pressure_pa) { q.cell_patch[c] = np; ++added; }
    if (!added) break;
  }
  FilmSummary& sum = S.summary;
  sum.newton_iterations = rounds + 1;
  if (rounds >= o.max_clamp_iterations && sum.ok()) {
    sum.status = SolveStatus::NotConverged;
    sum.message = "Swift-Stieber clamping did not settle in " + std::to_string(o.max_clamp_iterations) + " re-solves";
  }
  // Back to the caller's patches; clamped cells are cavitated film cells.
  if (!S.patch_mass_flow_kg_per_s.empty()) {
    S.patch_mass_flow_kg_per_s.pop_back();
    S.patch_volume_flow_m3_per_s.pop_back();
    S.patch_pressure_flow_w.pop_back();
  }
  S.cavitated.assign(pr.grid->cells(), 0);
  S.theta.assign(pr.grid->cells(), 1.0);
  sum.cavitated_cells = 0;
  double clamped_squeeze = 0;
  for (int c = 0; c < pr.grid->cells(); ++c)
    if (q.cell_patch[c] == np) {
      S.cavitated[c] = 1;
      ++sum.cavitated_cells;
      const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
      clamped_squeeze += S.rho_kg_per_m3[c] * dh * pr.film_area(c);
    }
  // net = real patch flows + squeeze of every film cell (the clamp patch's inflow is the error)
  double net = S.squeeze_mass_rate_kg_per_s + clamped_squeeze;
  for (double m : S.patch_mass_flow_kg_per_s) net += m;
  S.net_mass_error_kg_per_s = net;
  S.squeeze_mass_rate_kg_per_s += clamped_squeeze;
  sum.wall_time_s = seconds_since(t0);
  return S;
}

}  // namespace egm::cavitation
