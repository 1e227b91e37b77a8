#pragma once
// Structured 2D finite-volume grid, Cartesian (x, y) or polar (r, theta): the
// same film solver runs on rectangles (verification problems) and on each
// gear's lateral face (polar, in the gear frame). xi = x or r (faces may be
// non-uniform), eta = y or theta (uniform, optionally periodic).
// Cell (i, j): i along xi, j along eta; linear index j * n_xi + i.
#include <cassert>
#include <vector>

namespace egm {

enum class Coords { Cartesian, Polar };

struct StructuredGrid {
  Coords coords = Coords::Cartesian;
  std::vector<double> xi_faces;  // n_xi + 1 increasing values (m)
  double eta0 = 0, eta1 = 1;     // y range (m) or theta range (rad)
  int n_eta = 1;
  bool periodic_eta = false;

  static StructuredGrid cartesian(double x0, double x1, int nx, double y0, double y1, int ny,
                                  bool periodic_y = false);
  static StructuredGrid polar(double r0, double r1, int nr, double t0, double t1, int nt,
                              bool periodic_theta);

  int n_xi() const { return static_cast<int>(xi_faces.size()) - 1; }
  int cells() const { return n_xi() * n_eta; }
  int index(int i, int j) const { return j * n_xi() + i; }
  // The cell across `side` of cell c (0 xi-, 1 xi+, 2 eta-, 3 eta+), across
  // the periodic seam if eta is periodic; -1 at the domain's edge.
  int neighbour(int c, int side) const {
    const int nx = n_xi(), i = c % nx, j = c / nx;
    switch (side) {
      case 0: return i > 0 ? c - 1 : -1;
      case 1: return i < nx - 1 ? c + 1 : -1;
      case 2: return j > 0 ? c - nx : periodic_eta ? c + (n_eta - 1) * nx : -1;
      default: return j < n_eta - 1 ? c + nx : periodic_eta ? c - (n_eta - 1) * nx : -1;
    }
  }
  double d_eta() const { return (eta1 - eta0) / n_eta; }
  double xi_c(int i) const { return 0.5 * (xi_faces[i] + xi_faces[i + 1]); }
  double d_xi(int i) const { return xi_faces[i + 1] - xi_faces[i]; }
  double eta_c(int j) const { return eta0 + (j + 0.5) * d_eta(); }
  // Cell area (m^2); exact annular-sector area in polar coordinates.
  double area(int i) const {
    return coords == Coords::Cartesian ? d_xi(i) * d_eta()
                                       : 0.5 * (xi_faces[i + 1] * xi_faces[i + 1] - xi_faces[i] * xi_faces[i]) * d_eta();
  }
  // Length (m) of the face at xi = xi_faces[f] spanning one eta cell.
  double xi_face_length(int f) const {
    return coords == Coords::Cartesian ? d_eta() : xi_faces[f] * d_eta();
  }
  // Length (m) of an eta-face of column i, and the centre-to-centre distance across it.
  double eta_face_length(int i) const { return d_xi(i); }
  double eta_spacing(int i) const { return coords == Coords::Cartesian ? d_eta() : xi_c(i) * d_eta(); }
  // Metric length along eta at radius/position of column i (m per unit eta).
  double eta_metric(int i) const { return coords == Coords::Cartesian ? 1.0 : xi_c(i); }
};

// Cut cells: a film cell c whose neighbour across `side` (0 xi-, 1 xi+, 2 eta-,
// 3 eta+) is a patch cell, with the true boundary at `fraction` of the
// centre-to-centre distance. Returns the signed area (m^2) of the strip
// between the shared face and the boundary (> 0: the film extends past the face).
double cut_strip_area(const StructuredGrid& g, int c, int side, double fraction);

}  // namespace egm
