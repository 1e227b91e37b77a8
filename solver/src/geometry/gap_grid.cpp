// The gap grid of one gear at one shaft angle (egm/gap.hpp, docs/model.md §1):
// the cells' labels (film or a Dirichlet patch) by GapClassifier, the located
// boundary between labels (cut cells) and the film load areas.
#include "egm/gap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace egm {

int GapGrid::film_cells() const {
  return static_cast<int>(std::count(cell_patch.begin(), cell_patch.end(), kFilm));
}


double GapGrid::area_of(int label) const {
  double a = 0;
  const int nx = grid.n_xi();
  for (int c = 0; c < grid.cells(); ++c) {
    if (cell_patch[c] != label) continue;
    a += grid.area(c % nx);
    for (int s = 0; s < 4; ++s) a += cut_strip_area(c, s);
  }
  return a;
}

double GapGrid::cut_strip_area(int c, int side) const {
  const double f = boundary_fraction[4 * static_cast<std::size_t>(c) + side];
  return std::isnan(f) ? 0.0 : egm::cut_strip_area(grid, c, side, f);
}

GapClassifier::GapClassifier(const Design& d, const GearPair& pair, const GapGrid& gg)
    : g_(pair.gear()), gg_(gg), grooves_(d.bushing.grooves), outline_(d.bushing.outline_m) {
  // the grooves' bounding boxes: most points lie outside them, and the
  // point-in-polygon test is otherwise most of the labelling's time
  for (const Groove& gr : grooves_) gbox_.push_back(gr.polygon_m.bounds());
  // gear frame -> bushing frame with its rotation's cosine and sine taken
  // once (per point they would be a third of the labelling's time)
  cf_ = std::cos(gg.frame_angle_rad);
  sf_ = std::sin(gg.frame_angle_rad);
}

int GapClassifier::at(double r, double t, Vec2 pb, int* groove_kind_mask) const {
  int groove = -1;
  for (std::size_t k = 0; k < grooves_.size(); ++k) {
    if (gbox_[k].contains(pb) && grooves_[k].polygon_m.contains(pb)) { groove = static_cast<int>(k); break; }
  }
  if (!g_.is_material(r, t)) {
    if (groove >= 0 && groove_kind_mask) *groove_kind_mask = grooves_[groove].kind == GrooveKind::HP ? 1 : 2;
    return gg_.space_patch(g_.space_index(t));
  }
  if (groove >= 0) return gg_.groove_patch(groove);
  if (!outline_.contains(pb)) return gg_.uncovered_patch();
  return GapGrid::kFilm;
}

namespace {
// A gear-frame point (r, theta) in Cartesian coordinates.
Vec2 polar_to_xy(std::array<double, 2> rt) { return Vec2{rt[0] * std::cos(rt[1]), rt[0] * std::sin(rt[1])}; }

// A polygon's signed area (shoelace) and, if it is not zero, its centroid.
void polygon_area_centroid(const std::vector<Vec2>& P, double* area, Vec2* centroid) {
  double a = 0, cx = 0, cy = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const Vec2 p = P[k], q = P[(k + 1) % P.size()];
    const double cr = p.x * q.y - q.x * p.y;
    a += cr;
    cx += (p.x + q.x) * cr;
    cy += (p.y + q.y) * cr;
  }
  *area = 0.5 * a;
  if (a != 0) *centroid = Vec2{cx / (3 * a), cy / (3 * a)};
}

// Grid node (i, j) of gg's grid, (r, theta).
std::array<double, 2> node_rt(const StructuredGrid& G, int i, int j) {
  return std::array<double, 2>{G.xi_faces[i], G.eta0 + j * G.d_eta()};
}

// Whether each grid node (j * (n_xi + 1) + i; theta periodic: n_eta node
// lines) is in the film. A node among cells of one kind (all film or none)
// is of that kind; the others are classified (a tenth of the nodes: the test
// is most of the cost).
template <class IsFilm>
std::vector<char> film_nodes(const GapGrid& gg, IsFilm is_film) {
  const StructuredGrid& G = gg.grid;
  const int nx = G.n_xi(), ny = G.n_eta;
  const int nnx = nx + 1;
  std::vector<char> film(static_cast<std::size_t>(nnx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nnx; ++i) {
      int n_film = 0, n_cells = 0;
      for (int jj : {(j + ny - 1) % ny, j})
        for (int ii : {i - 1, i})
          if (ii >= 0 && ii < nx) {
            ++n_cells;
            n_film += gg.cell_patch[G.index(ii, jj)] == GapGrid::kFilm;
          }
      char& f = film[static_cast<std::size_t>(j) * nnx + i];
      if (n_film == 0 || n_film == n_cells) { f = n_film > 0; continue; }
      const auto rt = node_rt(G, i, j);  // the bore and tip circles' nodes just inside the annulus
      const double r = std::clamp(rt[0], G.xi_faces.front() * (1 + 1e-12), G.xi_faces.back() * (1 - 1e-12));
      f = is_film(r, rt[1]);
    }
  return film;
}

// GapGrid::film_load_area_m2 and film_load_centre_bushing_m from the film
// test of a gear-frame point (r, t): film corners of each cell plus the
// boundary's crossings of its edges (bisection) make the polygon of its film
// part; its area (shoelace, scaled by the cell's exact polar area over its
// corner polygon's) and centroid.
template <class IsFilm, class ToBushing>
void film_load_areas(GapGrid& gg, IsFilm is_film, ToBushing to_bushing) {
  const StructuredGrid& G = gg.grid;
  const int nx = G.n_xi(), ny = G.n_eta;
  const int nnx = nx + 1;  // nodes per theta line; theta periodic (ny node lines)
  const std::vector<char> film = film_nodes(gg, is_film);
  // The crossing on the segment a -> b (a film, b not, or the reverse): the
  // fraction from a, by bisection.
  auto crossing = [&](std::array<double, 2> a, std::array<double, 2> b, bool a_film) {
    double lo = 0, hi = 1;
    for (int it = 0; it < 12; ++it) {
      const double m = 0.5 * (lo + hi);
      (is_film(a[0] + m * (b[0] - a[0]), a[1] + m * (b[1] - a[1])) == a_film ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
  };
  gg.film_load_area_m2.assign(G.cells(), 0.0);
  gg.film_load_centre_bushing_m = gg.centre_bushing_m;
  std::vector<Vec2> P;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = G.index(i, j);
      const int jn = j + 1;  // node line j + 1 (periodic: ny is node line 0 at theta + 2 pi)
      const std::array<std::array<double, 2>, 4> rt = {node_rt(G, i, j), node_rt(G, i + 1, j), node_rt(G, i + 1, jn),
                                                       node_rt(G, i, jn)};
      const int jw = jn % ny;
      const bool f[4] = {film[static_cast<std::size_t>(j) * nnx + i] != 0,
                         film[static_cast<std::size_t>(j) * nnx + i + 1] != 0,
                         film[static_cast<std::size_t>(jw) * nnx + i + 1] != 0,
                         film[static_cast<std::size_t>(jw) * nnx + i] != 0};
      const int nf = f[0] + f[1] + f[2] + f[3];
      if (nf == 4) { gg.film_load_area_m2[c] = G.area(i); continue; }
      if (nf == 0) continue;
      P.clear();
      for (int k = 0; k < 4; ++k) {
        const int l = (k + 1) % 4;
        if (f[k]) P.push_back(polar_to_xy(rt[k]));
        if (f[k] != f[l]) {
          const double s = crossing(rt[k], rt[l], f[k]);
          P.push_back(polar_to_xy({rt[k][0] + s * (rt[l][0] - rt[k][0]), rt[k][1] + s * (rt[l][1] - rt[k][1])}));
        }
      }
      double a_part = 0, a_cell = 0;
      Vec2 cen{0, 0}, cen_cell{0, 0};
      polygon_area_centroid(P, &a_part, &cen);
      polygon_area_centroid({polar_to_xy(rt[0]), polar_to_xy(rt[1]), polar_to_xy(rt[2]), polar_to_xy(rt[3])}, &a_cell,
                            &cen_cell);
      if (!(a_cell > 0) || !(a_part > 0)) continue;
      gg.film_load_area_m2[c] = G.area(i) * std::min(1.0, a_part / a_cell);
      gg.film_load_centre_bushing_m[c] = to_bushing(cen);
    }
}
}  // namespace

namespace {
// gg's identity and patch list (grid not set)
GapGrid gap_grid_header(const Design& d, const GearPair& pair, int gear, double phi) {
  const Gear& g = pair.gear();
  GapGrid gg;
  gg.gear = gear;
  gg.phi_rad = phi;
  gg.teeth = g.teeth();
  gg.centre_m = pair.centre(gear);
  gg.frame_angle_rad = pair.frame_angle(gear, phi);
  gg.patches.push_back({"drain", PatchKind::Drain, 0});
  gg.patches.push_back({"tip", PatchKind::Tip, 0});
  for (int k = 0; k < g.teeth(); ++k)
    gg.patches.push_back({"space_" + std::to_string(k), PatchKind::ToothSpace, k});
  const auto& grooves = d.bushing.grooves;
  for (std::size_t k = 0; k < grooves.size(); ++k)
    gg.patches.push_back({"groove:" + grooves[k].name, PatchKind::Groove, static_cast<int>(k)});
  gg.patches.push_back({"uncovered", PatchKind::Uncovered, 0});
  gg.space_groove_mask.assign(g.teeth(), 0);
  return gg;
}

// Every cell's label (from its centre), the tooth spaces' groove masks, and
// where two labels meet the boundary's position (GapGrid::boundary_fraction).
void label_cells(const GearPair& pair, const GapClassifier& classify, GapGrid& gg) {
  const Gear& g = pair.gear();
  const StructuredGrid& G = gg.grid;
  gg.cell_patch.assign(G.cells(), GapGrid::kFilm);
  gg.centre_bushing_m.resize(G.cells());
  for (int j = 0; j < G.n_eta; ++j) {
    const double t = G.eta_c(j), ct = std::cos(t), st = std::sin(t);  // (once a row)
    for (int i = 0; i < G.n_xi(); ++i) {
      const double r = G.xi_c(i);
      const int idx = G.index(i, j);
      gg.centre_bushing_m[idx] = classify.to_bushing({r * ct, r * st});
      int mask = 0;
      gg.cell_patch[idx] = classify.at(r, t, gg.centre_bushing_m[idx], &mask);
      if (mask) gg.space_groove_mask[g.space_index(t)] |= mask;
    }
  }
  // Where two labels meet (film and a patch, or two patches), locate the true
  // boundary on the line between the two centres by bisection: the film
  // solver applies the patch pressure there (cut cells), and every area is
  // corrected by the strip between the shared face and the boundary.
  gg.boundary_fraction.assign(4 * static_cast<std::size_t>(G.cells()), std::numeric_limits<double>::quiet_NaN());
  const int nx = G.n_xi();
  for (int j = 0; j < G.n_eta; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = G.index(i, j);
      const int own = gg.cell_patch[c];
      const double r0 = G.xi_c(i), t0 = G.eta_c(j);
      for (int s = 1; s < 4; s += 2) {  // each face once (xi+ and eta+); the neighbour gets 1 - f
        const int nb = G.neighbour(c, s);
        if (nb < 0 || gg.cell_patch[nb] == own) continue;
        const double dr = s == 1 ? G.xi_c(i + 1) - r0 : 0, dt = s == 3 ? G.d_eta() : 0;
        double lo = 0, hi = 1;  // own label at lo, the neighbour's at hi
        for (int it = 0; it < 14; ++it) {
          const double m = 0.5 * (lo + hi);
          (classify(r0 + m * dr, t0 + m * dt) == own ? lo : hi) = m;
        }
        const double f = std::clamp(0.5 * (lo + hi), 0.05, 0.95);
        gg.boundary_fraction[4 * static_cast<std::size_t>(c) + s] = f;
        gg.boundary_fraction[4 * static_cast<std::size_t>(nb) + (s - 1)] = 1 - f;
      }
    }
}
}  // namespace

GapGrid build_gap_grid(const Design& d, const GearPair& pair, int gear, double phi, const GridOptions& opt) {
  const Gear& g = pair.gear();
  GapGrid gg = gap_grid_header(d, pair, gear, phi);
  gg.grid = StructuredGrid::polar(g.bore_radius(), g.tip_radius(), opt.n_r(), 0.0, 2 * kPi,
                                  opt.n_theta(g.teeth()), true);
  const GapClassifier classify(d, pair, gg);
  label_cells(pair, classify, gg);
  film_load_areas(gg, [&](double r, double t) { return classify(r, t) == GapGrid::kFilm; },
                  [&](Vec2 q) { return classify.to_bushing(q); });
  return gg;
}

GapGrid build_gap_subgrid(const Design& d, const GearPair& pair, int gear, double phi, const StructuredGrid& sub) {
  GapGrid gg = gap_grid_header(d, pair, gear, phi);
  gg.grid = sub;
  const GapClassifier classify(d, pair, gg);
  label_cells(pair, classify, gg);
  return gg;
}

}  // namespace egm
