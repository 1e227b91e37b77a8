#pragma once
// The outputs of a solved film (docs/model.md §7) that the Reynolds solve
// fills in (the public ones, film_shear and film_force: egm/film.hpp).
#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"

namespace egm::film {

// Fluxes, squeeze and the discrete mass balance with the final density and
// film fraction (the Couette flux carries theta from the upstream cell):
// S's patch flows, face mass flows, Poiseuille dissipation, squeeze rates and
// net mass error (S.p_pa holds the pressures). Returns the largest cell mass
// imbalance over the mass-flow scale.
double film_mass_balance(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmState& s,
                         FilmSolution& S);

// Density and viscosity per cell at S.p_pa and the cell's temperature.
void cell_properties(const FilmProblem& pr, const Discretization& D, FilmSolution& S);

// The pressure gradient per film cell from its face pressures.
void pressure_gradients(const FilmProblem& pr, const Discretization& D, FilmSolution& S);

}  // namespace egm::film
