// The extruded, body-fitted hexahedral mesh of a footprint (fe.hpp, docs/model.md §9).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "structure/fe.hpp"

namespace egm::fe {

std::vector<double> aligned_lines(double lo, double hi, double h, double align) {
  if (!(h > 0) || !(hi > lo)) throw std::invalid_argument("aligned_lines: need h > 0 and hi > lo");
  const double start = std::floor(lo / align + 1e-9) * align;
  const int n = std::max(1, static_cast<int>(std::ceil((hi - start) / h - 1e-9)));
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) v[i] = start + i * h;
  return v;
}

std::vector<double> graded_layers(double t, int n, double growth) {
  std::vector<double> z(n + 1, 0.0);
  const double g = growth > 0 ? growth : 1.0;
  const double t0 = std::abs(g - 1) < 1e-12 ? t / n : t * (g - 1) / (std::pow(g, n) - 1);
  double dz = t0;
  for (int k = 1; k <= n; ++k, dz *= g) z[k] = z[k - 1] + dz;
  z[n] = t;
  return z;
}

Eigen::Vector3d ExtrudedMesh::position(int id) const {
  const int nl = layers() + 1;
  const Vec2 p = plane_xy[id / nl];
  return {p.x, p.y, zs[id % nl]};
}

std::array<int, 8> ExtrudedMesh::element_nodes(int c, int k) const {
  const auto& q = cell_nodes[c];
  return {node(q[0], k),     node(q[1], k),     node(q[2], k),     node(q[3], k),
          node(q[0], k + 1), node(q[1], k + 1), node(q[2], k + 1), node(q[3], k + 1)};
}

double ExtrudedMesh::cell_area(int c) const {
  Polygon p;
  for (int a : cell_nodes[c]) p.pts.push_back(plane_xy[a]);
  return p.signed_area();
}

Vec2 ExtrudedMesh::cell_centroid(int c) const {
  Polygon p;
  for (int a : cell_nodes[c]) p.pts.push_back(plane_xy[a]);
  return p.centroid();
}

namespace {

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// Smallest Jacobian determinant of the bilinear quad at its 2 x 2 Gauss
// points relative to the grid cell's (1 for an undistorted cell), and the
// smallest corner value (negative: inverted corner).
struct QuadQuality { double gauss, corner; };
QuadQuality quad_quality(const std::array<Vec2, 4>& q, double grid_area) {
  constexpr double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  QuadQuality r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const double g = 1.0 / std::sqrt(3.0);
  for (int k = 0; k < 4; ++k) {
    const double xi = s[k][0] * g, eta = s[k][1] * g;
    Vec2 dxi{0, 0}, deta{0, 0};
    for (int a = 0; a < 4; ++a) {
      dxi = dxi + q[a] * (0.25 * s[a][0] * (1 + s[a][1] * eta));
      deta = deta + q[a] * (0.25 * s[a][1] * (1 + s[a][0] * xi));
    }
    r.gauss = std::min(r.gauss, 4 * cross(dxi, deta) / grid_area);
    const Vec2 prev = q[(k + 3) % 4], cur = q[k], next = q[(k + 1) % 4];
    r.corner = std::min(r.corner, cross(next - cur, prev - cur) / grid_area);
  }
  return r;
}

// The tensor grid's cells that form the core (grid slot j * nx + i).
struct CoreCells {
  int nx = 0, ny = 0;
  std::vector<char> core;
  CoreCells(int nx_, int ny_) : nx(nx_), ny(ny_), core(static_cast<std::size_t>(nx_) * ny_, 0) {}
  std::size_t slot(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  bool is_core(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny && core[slot(i, j)]; }
};

// Grid node (i, j) of the mesh's tensor grid.
std::size_t grid_node(const ExtrudedMesh& m, int i, int j) { return static_cast<std::size_t>(j) * (m.nx + 1) + i; }

// Without boundary fitting: the cells whose centre is inside (a staircase).
CoreCells cells_with_centre_inside(const Footprint& fp, const ExtrudedMesh& m) {
  CoreCells cc(m.nx, m.ny);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i)
      cc.core[cc.slot(i, j)] = fp.contains({0.5 * (m.xs[i] + m.xs[i + 1]), 0.5 * (m.ys[j] + m.ys[j + 1])});
  return cc;
}

// Clean the staircase: no cells touching only at a corner, no spikes.
// Each pass marks on the current state, then removes (order-independent,
// so a mirror-symmetric footprint gives a mirror-symmetric mesh).
void clean_staircase(CoreCells& cc) {
  const int nx = cc.nx, ny = cc.ny;
  for (int pass = 0; pass < 1000; ++pass) {
    std::vector<std::size_t> drop;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const bool sw = cc.is_core(i - 1, j - 1), se = cc.is_core(i, j - 1), nw = cc.is_core(i - 1, j),
                   ne = cc.is_core(i, j);
        if (sw && ne && !se && !nw) { drop.push_back(cc.slot(i - 1, j - 1)); drop.push_back(cc.slot(i, j)); }
        if (se && nw && !sw && !ne) { drop.push_back(cc.slot(i, j - 1)); drop.push_back(cc.slot(i - 1, j)); }
      }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!cc.core[cc.slot(i, j)]) continue;
        const int exposed = !cc.is_core(i - 1, j) + !cc.is_core(i + 1, j) + !cc.is_core(i, j - 1) + !cc.is_core(i, j + 1);
        if (exposed >= 3) drop.push_back(cc.slot(i, j));
      }
    if (drop.empty()) break;
    for (std::size_t k : drop) cc.core[k] = 0;
  }
}

// With boundary fitting: the cells whose centre is inside and whose corners
// lie at least 0.3 cell widths inside, the staircase cleaned.
CoreCells cells_deep_inside(const Footprint& fp, const ExtrudedMesh& m) {
  constexpr double kCoreDepth = 0.3;  // core corners at least this many cell widths inside
  const int nx = m.nx, ny = m.ny;
  CoreCells cc(nx, ny);
  std::vector<double> depth((nx + 1) * static_cast<std::size_t>(ny + 1));  // signed distance, > 0 inside
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const Vec2 p{m.xs[i], m.ys[j]};
      const double d = fp.boundary_distance(p);
      depth[grid_node(m, i, j)] = fp.contains(p) ? d : -d;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double h = std::min(m.xs[i + 1] - m.xs[i], m.ys[j + 1] - m.ys[j]);
      const Vec2 c{0.5 * (m.xs[i] + m.xs[i + 1]), 0.5 * (m.ys[j] + m.ys[j + 1])};
      bool ok = fp.contains(c);
      for (int a = 0; a < 4 && ok; ++a) ok = depth[grid_node(m, i + (a == 1 || a == 2), j + (a >= 2))] >= kCoreDepth * h;
      cc.core[cc.slot(i, j)] = ok;
    }
  clean_staircase(cc);
  return cc;
}

// The core's plane nodes and cells (in grid-slot order).
void add_core_cells(const CoreCells& cc, ExtrudedMesh& m) {
  const int nx = m.nx, ny = m.ny;
  m.cell_of_slot.assign(static_cast<std::size_t>(nx) * ny, -1);
  std::vector<int> node_of_grid(static_cast<std::size_t>(nx + 1) * (ny + 1), -1);
  auto grid_node_id = [&](int i, int j) {
    int& id = node_of_grid[grid_node(m, i, j)];
    if (id < 0) { id = static_cast<int>(m.plane_xy.size()); m.plane_xy.push_back({m.xs[i], m.ys[j]}); }
    return id;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!cc.core[cc.slot(i, j)]) continue;
      m.cell_of_slot[cc.slot(i, j)] = m.cells();
      m.cell_ij.push_back({i, j});
      m.cell_nodes.push_back({grid_node_id(i, j), grid_node_id(i + 1, j), grid_node_id(i + 1, j + 1), grid_node_id(i, j + 1)});
    }
  m.core_cells = m.cells();
}

// The core's staircase edges (core on the left, going counter-clockwise
// round each cell): plane node ids (A, B) and the cell's size.
struct StaircaseEdges {
  std::vector<std::array<int, 2>> nodes;
  std::vector<double> h;
};

StaircaseEdges staircase_edges(const CoreCells& cc, const ExtrudedMesh& m) {
  StaircaseEdges se;
  for (int c = 0; c < m.core_cells; ++c) {
    const int i = m.cell_ij[c][0], j = m.cell_ij[c][1];
    const auto& q = m.cell_nodes[c];
    const double h = std::min(m.xs[i + 1] - m.xs[i], m.ys[j + 1] - m.ys[j]);
    if (!cc.is_core(i, j - 1)) { se.nodes.push_back({q[0], q[1]}); se.h.push_back(h); }
    if (!cc.is_core(i + 1, j)) { se.nodes.push_back({q[1], q[2]}); se.h.push_back(h); }
    if (!cc.is_core(i, j + 1)) { se.nodes.push_back({q[2], q[3]}); se.h.push_back(h); }
    if (!cc.is_core(i - 1, j)) { se.nodes.push_back({q[3], q[0]}); se.h.push_back(h); }
  }
  return se;
}

// Projections of the staircase nodes onto the boundary, added as plane
// nodes; convex corners take the nearest free staircase node. Returns each
// staircase node's projection (-1 for the others).
std::vector<int> add_projected_nodes(const Footprint& fp, const StaircaseEdges& se, ExtrudedMesh& m) {
  std::vector<int> proj(m.plane_xy.size(), -1);
  std::vector<double> node_h(m.plane_xy.size(), 0);
  std::vector<int> stair;
  for (std::size_t e = 0; e < se.nodes.size(); ++e)
    for (int a : se.nodes[e]) {
      if (node_h[a] == 0) stair.push_back(a);
      node_h[a] = std::max(node_h[a], se.h[e]);
    }
  std::vector<Vec2> target(m.plane_xy.size());
  for (int a : stair) target[a] = fp.closest_boundary_point(m.plane_xy[a]);
  std::vector<char> cornered(m.plane_xy.size(), 0);
  for (Vec2 v : fp.convex_corners()) {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (int a : stair) {
      const double d = (m.plane_xy[a] - v).norm();
      if (!cornered[a] && d < bd && d < 2 * node_h[a]) { bd = d; best = a; }
    }
    if (best >= 0) { target[best] = v; cornered[best] = 1; }
  }
  for (int a : stair) {
    proj[a] = static_cast<int>(m.plane_xy.size());
    m.plane_xy.push_back(target[a]);
  }
  return proj;
}

// Buffer quads (A, A', B', B), kept where not inverted or flattened.
void add_buffer_quads(const StaircaseEdges& se, const std::vector<int>& proj, ExtrudedMesh& m) {
  constexpr double kMinGaussJacobian = 0.05;  // of the grid cell's
  for (std::size_t e = 0; e < se.nodes.size(); ++e) {
    const int A = se.nodes[e][0], B = se.nodes[e][1];
    const std::array<int, 4> q{A, proj[A], proj[B], B};
    const std::array<Vec2, 4> x{m.plane_xy[q[0]], m.plane_xy[q[1]], m.plane_xy[q[2]], m.plane_xy[q[3]]};
    const QuadQuality qq = quad_quality(x, se.h[e] * se.h[e]);
    if (qq.gauss < kMinGaussJacobian || qq.corner < -1e-9) { ++m.dropped_buffer_cells; continue; }
    m.cell_ij.push_back({-1, -1});
    m.cell_nodes.push_back(q);
    ++m.buffer_cells;
  }
}

// Drop plane nodes no cell uses (renumbered in the order the cells use them).
void drop_unused_nodes(ExtrudedMesh& m) {
  std::vector<int> renum(m.plane_xy.size(), -1);
  std::vector<Vec2> xy;
  for (auto& q : m.cell_nodes)
    for (int& a : q) {
      if (renum[a] < 0) { renum[a] = static_cast<int>(xy.size()); xy.push_back(m.plane_xy[a]); }
      a = renum[a];
    }
  m.plane_xy = std::move(xy);
}

// The buffer layer: quadrilaterals joining the core's boundary nodes to
// their closest points on the true boundary.
void add_buffer_layer(const Footprint& fp, const CoreCells& cc, ExtrudedMesh& m) {
  const StaircaseEdges se = staircase_edges(cc, m);
  const std::vector<int> proj = add_projected_nodes(fp, se, m);
  add_buffer_quads(se, proj, m);
  drop_unused_nodes(m);
}

// Mesh boundary: nodes on an edge of exactly one cell.
void mark_boundary_nodes(ExtrudedMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (const auto& q : m.cell_nodes)
    for (int a = 0; a < 4; ++a) ++count[{std::min(q[a], q[(a + 1) % 4]), std::max(q[a], q[(a + 1) % 4])}];
  m.plane_on_boundary.assign(m.plane_xy.size(), 0);
  for (const auto& [e, n] : count)
    if (n == 1) m.plane_on_boundary[e.first] = m.plane_on_boundary[e.second] = 1;
}

// Greedy colouring: cells sharing a node get different colours.
void colour_cells(ExtrudedMesh& m) {
  std::vector<std::vector<int>> cells_of(m.plane_xy.size());
  for (int c = 0; c < m.cells(); ++c)
    for (int a : m.cell_nodes[c]) cells_of[a].push_back(c);
  m.cell_colour.assign(m.cells(), -1);
  for (int c = 0; c < m.cells(); ++c) {
    unsigned used = 0;
    for (int a : m.cell_nodes[c])
      for (int o : cells_of[a])
        if (m.cell_colour[o] >= 0 && m.cell_colour[o] < 32) used |= 1u << m.cell_colour[o];
    int col = 0;
    while (used & (1u << col)) ++col;
    m.cell_colour[c] = col;
  }
}

}  // namespace

ExtrudedMesh build_extruded_mesh(const Footprint& fp, std::vector<double> xs, std::vector<double> ys,
                                 std::vector<double> zs, std::vector<int> layer_material, bool fit_boundary) {
  ExtrudedMesh m;
  m.xs = std::move(xs);
  m.ys = std::move(ys);
  m.zs = std::move(zs);
  m.layer_material = std::move(layer_material);
  if (m.xs.size() < 2 || m.ys.size() < 2 || m.zs.size() < 2)
    throw std::invalid_argument("build_extruded_mesh: need at least one cell in x, y and z");
  if (static_cast<int>(m.layer_material.size()) != m.layers())
    throw std::invalid_argument("build_extruded_mesh: layer_material has " + std::to_string(m.layer_material.size()) +
                                " entries for " + std::to_string(m.layers()) + " layers");
  m.nx = static_cast<int>(m.xs.size()) - 1;
  m.ny = static_cast<int>(m.ys.size()) - 1;
  const CoreCells core = fit_boundary ? cells_deep_inside(fp, m) : cells_with_centre_inside(fp, m);
  add_core_cells(core, m);
  if (m.core_cells == 0)
    throw std::invalid_argument("build_extruded_mesh: no grid cell lies inside the footprint (cells too coarse?)");
  if (fit_boundary) add_buffer_layer(fp, core, m);
  mark_boundary_nodes(m);
  colour_cells(m);
  return m;
}

}  // namespace egm::fe
