#pragma once
// The finite-volume discretisation of the average-flow Reynolds equation on
// the gap grid (docs/model.md §4): per film cell its flow coefficients, per
// face its Poiseuille conductance (after the Kirchhoff transform) and its
// Couette transport, per cell its squeeze volume rate.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "egm/film.hpp"

namespace egm::film {

// Per-cell film coefficients.
struct CellCoef {
  double k;     // phi_x h^3 / 12 (m^3): Poiseuille coefficient after the Kirchhoff transform
  double ht;    // h_T + sigma phi_s (m): the height the Couette velocity U/2 carries
  double phic;  // d h_T / d h
  double dk, dht, dphic;  // their derivatives with respect to h (0 below the floor)
};

// A face between film cell P and film cell N (interior), or a film cell and a
// Dirichlet patch (boundary). couette = (U_n / 2) * ht_face * L, positive out of P.
struct InteriorFace { int P, N; double a, couette; double L, dP, dN, un; int sP, sN; };  // sP, sN: side of P, of N
struct BoundaryFace { int P; int patch; double p_face, a, couette; double L, dP, un; int sP; };

struct TemperatureFactors {
  std::vector<double> conductance, viscosity_part;
};

struct Discretization {
  std::vector<int> unknown;          // cell -> unknown index or -1
  std::vector<int> cell_of;          // unknown -> cell
  std::vector<CellCoef> coef;        // per cell (film cells)
  std::vector<InteriorFace> inner;
  std::vector<BoundaryFace> bnd;
  std::vector<double> squeeze;       // per unknown: phi_c dh/dt A (m^3/s), times rho gives mass rate
  std::vector<double> area;          // per unknown: the cell's film area (FilmProblem::film_area, m^2)
  // per unknown, with a temperature field (FilmProblem::temperature_k_cell):
  // the Poiseuille conductance's temperature factor and the viscosity law's
  // temperature part (Fluid::viscosity_temperature_part); null without one
  std::shared_ptr<const TemperatureFactors> temperature;
};

// The roughness the solver works with (docs/model.md §4): sigma (0 without
// flow factors), the shear flow factor's roughness ratio, and the film
// thickness floor (max(h_floor_m, h_floor_sigma_fraction sigma), §2).
struct SolverRoughness { double sigma_m = 0, ratio = 0, h_floor_m = 0; };
SolverRoughness solver_roughness(const FilmProblem& pr, const FilmOptions& o);

// A solution on the discretisation (of the density iteration or the JFO
// solver): what the linear responses and the outputs are computed from.
struct FilmState {
  const Eigen::VectorXd& x;           // the Kirchhoff variable Psi(p) per unknown
  const std::vector<double>& rho;     // density per cell
  const std::vector<double>& theta;   // fluid fraction per cell
};

// The discretisation of the problem; *err says what is wrong if it cannot be.
Discretization discretize(const FilmProblem& pr, const FilmOptions& o, std::string* err);

// FNV-1a hash of the Poiseuille matrix's pattern (the solver caches' key).
std::uint64_t pattern_key(const Discretization& D);

}  // namespace egm::film
