#pragma once
// The linear responses of a converged film to squeeze and gap modes
// (docs/model.md §4; the balance's film damping and stiffness, §11): the
// implicit step's Jacobian, by solving with the Jacobian of the solution's
// equations -- the full-film system's, or with JFO the complementarity
// system's at the solution's cavity set (dp = 0 in the cavity, where theta
// takes the change; the full-film system instead lets those cells' pressures
// move, which puts a cavitating film's stiffness off by enough to cost the
// period-map Newton a march period). All right-hand sides are built
// first and solved together (the factors are read once per block of columns,
// not once per column).
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"

namespace egm::film {

// The modes passed to solve_film (either may be null).
struct ResponseModes {
  const std::vector<std::vector<double>>* squeeze = nullptr;  // dh/dt per cell per unit rate
  const std::vector<std::vector<double>>* gap = nullptr;      // dh per cell per unit h_k
  std::size_t n_squeeze() const { return squeeze ? squeeze->size() : 0; }
  std::size_t n_gap() const { return gap ? gap->size() : 0; }
};

// Null if every mode has one value per cell, else what is wrong.
const char* mode_size_error(const ResponseModes& modes, int cells);

// The right-hand sides, one column per mode (the squeeze modes first): minus
// the residual's change per unit of the mode.
void response_rhs(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmState& s,
                  const ResponseModes& modes, Eigen::MatrixXd& B);

// The pressure responses (Pa per unit of the mode) from X, the solution of
// the Jacobian's system for B (dPsi per unknown), into S's
// squeeze_response_pa and gap_response_pa.
void response_pressures(const Discretization& D, const PsiTable& table, const FilmState& s,
                        const ResponseModes& modes, const Eigen::MatrixXd& X, int cells, FilmSolution& S);

}  // namespace egm::film
