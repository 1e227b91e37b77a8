#pragma once
// Where each JFO film solve of the march starts (docs/model.md §5): from the
// last solution of the same step and face (the same angle: cavity and
// pressure), else -- gap A -- from the nearest step's turned with the gear.
// A full warm start (no full-film solve first), which the film solver
// abandons for the full-film start if it does not converge from there; cold,
// a step's first solve takes ~3x a warm one. Not state: only speed.
#include <vector>

#include "balance/step_geometry.hpp"
#include "egm/film.hpp"

namespace egm::march {

class WarmStarts {
 public:
  WarmStarts(int steps, int faces) : theta_(steps, std::vector<std::vector<double>>(faces)), p_(theta_) {}
  // Gives pr its start at (step, face); `turn`: from a neighbouring step's
  // solution when this one has none yet (gap A's faces).
  void start(int step, int face, const StepGeometries& geometry, bool turn, FilmProblem& pr) const;
  // Keeps a converged JFO solution as the start of the next solve there.
  void keep(int step, int face, const FilmSolution& S);

 private:
  // The nearest step's solution (the last before `to` in the period, else
  // the first after it), turned with the gear; false if no step has one.
  bool turned_guess(int to, int face, const StepGeometries& geometry, std::vector<double>* theta,
                    std::vector<double>* p) const;
  std::vector<std::vector<std::vector<double>>> theta_, p_;  // [step][face]: fluid fraction, pressure (every cell)
};

}  // namespace egm::march
