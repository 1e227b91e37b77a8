#pragma once
// The bushing at one step, evaluated at a state h with rates r: each gap's
// films and contact, the loads and their derivatives, and the equilibrium's
// residual (docs/model.md §11). N = 4 (asymmetric): rows/columns 0-2 the
// floating bushing's equilibria and h0, h1, h2 (gap A), row/column 3 the
// gears' axial equilibrium and h_B.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "egm/film.hpp"
#include "march/march_types.hpp"

namespace egm::march {

// One gap's films at a step (both gears): problems, solutions, the asperity
// contact pressure on their cells, and what the balance takes from them.
struct GapEval {
  std::array<FilmProblem, 2> problem;
  std::array<FilmSolution, 2> film;
  std::array<std::vector<double>, 2> contact_p;
  // loads on the faces over each cell's exact film part, [F, sum F y, sum F x]
  Vec3 film_load = Vec3::Zero(), contact_load = Vec3::Zero();
  // their derivatives by the gap's modes (gap A: the plane's three, gap B:
  // its one uniform mode, in column 0): d(film load)/d(rates), d/dh
  Mat3 damping = Mat3::Zero(), film_stiffness = Mat3::Zero(), contact_stiffness = Mat3::Zero();
  double contact_area = 0;            // fraction of the film area in contact
  double contact_friction_power = 0;  // W
  // over the film cells' centres (the metrics' range includes the film's edge)
  double h_min = std::numeric_limits<double>::infinity(), h_avg = 0;
};

template <int N>
struct StepEval {
  bool ok = false;
  std::string message;
  VecN<N> residual = VecN<N>::Zero();  // film + contact + external - balance - friction (N = 4: [3] = F_A - F_B)
  MatN<N> damping = MatN<N>::Zero();   // d(load)/d(rates)
  MatN<N> contact_stiffness = MatN<N>::Zero();
  MatN<N> film_stiffness = MatN<N>::Zero();  // d(film load)/dh, rates held
  std::array<GapEval, kGaps<N>> gap;
  double friction_force = 0;      // casing friction F(v), resisting the motion (Eq. 3.41)
  double deformation_change = 0;  // max |u_new - u| of the EHD update (m)
  FaceFields<N> u_new;            // the deformation of this evaluation's pressures (EHD; N = 4: gap B's too)
  // the thinnest film of the step (both gaps): the Newton limiter's scale
  double gap_min() const {
    if constexpr (N == 4) return std::min(gap[0].h_min, gap[1].h_min);
    else return gap[0].h_min;
  }
  // face f's (gap f / 2, gear f % 2) problem, solution and contact pressure
  const FilmProblem& problem(int f) const { return gap[f / 2].problem[f % 2]; }
  const FilmSolution& film(int f) const { return gap[f / 2].film[f % 2]; }
  const std::vector<double>& contact_p(int f) const { return gap[f / 2].contact_p[f % 2]; }
};

}  // namespace egm::march
