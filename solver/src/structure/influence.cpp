// Bushing and gear influence matrices (egm/structure.hpp, docs/model.md §9):
// the models, the factorize-once / solve-in-blocks driver and the public
// entry points with their on-disk cache (cache.cpp).
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "egm/gear.hpp"
#include "structure/cache.hpp"
#include "structure/fe.hpp"

namespace egm {

bool StructureOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (!(element_size_m > 0 && std::isfinite(element_size_m))) return bad("element_size_m must be > 0");
  if (layers < 1) return bad("layers must be >= 1");
  if (panel_cells < 1) return bad("panel_cells must be >= 1");
  if (threads < 0) return bad("threads must be >= 0 (0 = TBB default)");
  if (!(layer_growth > 0 && layer_growth <= 4)) return bad("layer_growth must be in (0, 4]");
  if (rhs_block < 1) return bad("rhs_block must be >= 1");
  if (gear_cells_per_module < 0) return bad("gear_cells_per_module must be >= 0 (0 = element_size_m)");
  if (!std::isnan(bushing_thermal_depth_m) && !(bushing_thermal_depth_m > 0 && std::isfinite(bushing_thermal_depth_m)))
    return bad("bushing_thermal_depth_m must be > 0 (or NaN: the bushing thickness)");
  if (!std::isnan(gear_thermal_depth_m) && !(gear_thermal_depth_m > 0 && std::isfinite(gear_thermal_depth_m)))
    return bad("gear_thermal_depth_m must be > 0 (or NaN: the gear module)");
  return true;
}

std::string StructureSummary::BriefReport() const {
  char b[640];
  std::snprintf(b, sizeof b,
                "structure: %s%s, %d nodes, %d elements, %d DOFs, %d face + %d back panels; "
                "mesh %.2f s, factorization %.2f s (%.3g factor nonzeros, %.0f MB), influence %.2f s, total %.2f s; "
                "peak RSS %.0f MB%s%s",
                ok ? "ok" : "FAILED", from_cache ? " (from cache)" : "", nodes, elements, dofs, face_panels,
                back_panels, mesh_time_s, factorization_time_s, factor_nonzeros, factor_memory_mb,
                influence_time_s, wall_time_s, peak_memory_mb, message.empty() ? "" : ": ",
                message.c_str());
  return b;
}

namespace fe {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Layer interfaces of a solid of thickness t, with an optional face layer.
std::vector<double> layer_z(double t, double t_face, const StructureOptions& o, int* face_layers) {
  if (t_face <= 0) {
    *face_layers = 0;
    return graded_layers(t, o.layers, o.layer_growth);
  }
  const int nf = std::max(2, static_cast<int>(std::ceil(o.layers * t_face / t - 1e-9)));
  *face_layers = nf;
  std::vector<double> z = graded_layers(t_face, nf, 1.0);
  const std::vector<double> body = graded_layers(t - t_face, o.layers, o.layer_growth);
  for (std::size_t k = 1; k < body.size(); ++k) z.push_back(t_face + body[k]);
  return z;
}

// Grid lines covering the footprint's bounding box, aligned so that panel
// edges (panel_cells cells) fall on multiples of the panel size from the
// frame origin.
void grid_lines(const Polygon& outline, double h, double panel, std::vector<double>& xs, std::vector<double>& ys) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (Vec2 p : outline.pts) {
    x0 = std::min(x0, p.x); x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y); y1 = std::max(y1, p.y);
  }
  xs = aligned_lines(x0, x1, h, panel);
  ys = aligned_lines(y0, y1, h, panel);
}

// Panels: face cells grouped by the panel slot of their centroid.
PanelGrid make_panels(const ExtrudedMesh& m, const std::vector<char>& is_face_cell, double panel_size,
                      std::vector<int>& cell_panel) {
  PanelGrid g;
  g.origin_m = {m.xs.front(), m.ys.front()};
  g.panel_size_m = panel_size;
  g.nx = std::max(1, static_cast<int>(std::ceil((m.xs.back() - m.xs.front()) / panel_size - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil((m.ys.back() - m.ys.front()) / panel_size - 1e-9)));
  g.index.assign(static_cast<std::size_t>(g.nx) * g.ny, -1);
  cell_panel.assign(m.cells(), -1);
  std::vector<double> ax, ay;
  for (int c = 0; c < m.cells(); ++c) {
    if (!is_face_cell[c]) continue;
    const Vec2 cen = m.cell_centroid(c);
    const int i = std::clamp(static_cast<int>(std::floor((cen.x - g.origin_m.x) / panel_size)), 0, g.nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor((cen.y - g.origin_m.y) / panel_size)), 0, g.ny - 1);
    int& id = g.index[static_cast<std::size_t>(j) * g.nx + i];
    if (id < 0) {
      id = static_cast<int>(g.area_m2.size());
      g.area_m2.push_back(0);
      ax.push_back(0);
      ay.push_back(0);
    }
    const double a = m.cell_area(c);
    g.area_m2[id] += a;
    ax[id] += a * cen.x;
    ay[id] += a * cen.y;
    cell_panel[c] = id;
  }
  g.centre_m.resize(g.area_m2.size());
  for (std::size_t p = 0; p < g.area_m2.size(); ++p) g.centre_m[p] = {ax[p] / g.area_m2[p], ay[p] / g.area_m2[p]};
  g.prepare_interpolation();
  return g;
}

// Unit-pressure loads of the panels on the free DOFs (face: +z, back: -z).
Eigen::SparseMatrix<double> panel_loads(const ExtrudedMesh& m, const DofMap& dofs, const std::vector<int>& cell_panel,
                                        int panels, bool back) {
  std::vector<Eigen::Triplet<double>> t;
  const int k = back ? m.layers() : 0;
  const double sign = back ? -1.0 : 1.0;
  for (int c = 0; c < m.cells(); ++c) {
    if (cell_panel[c] < 0) continue;
    const auto w = cell_load_weights(m, c);
    for (int a = 0; a < 4; ++a) {
      const int f = dofs.free_index[3 * m.node(m.cell_nodes[c][a], k) + 2];
      if (f >= 0) t.emplace_back(f, cell_panel[c], sign * w[a]);
    }
  }
  Eigen::SparseMatrix<double> F(dofs.free, panels);
  F.setFromTriplets(t.begin(), t.end());
  return F;
}

// In-plane rigid-body constraints on a set of nodes of one layer: u_x = u_y = 0
// at the node nearest to `anchor`, u_y = 0 at the node farthest from it in x.
void fix_in_plane(const ExtrudedMesh& m, const std::vector<int>& plane_nodes, int k, Vec2 anchor,
                  std::vector<double>& pre) {
  if (plane_nodes.size() < 2) throw std::invalid_argument("fewer than two supported nodes: cannot fix the in-plane rigid motion");
  int a = plane_nodes[0];
  for (int p : plane_nodes)
    if ((m.plane_xy[p] - anchor).norm() < (m.plane_xy[a] - anchor).norm()) a = p;
  int b = -1;
  for (int p : plane_nodes)
    if (b < 0 || std::abs(m.plane_xy[p].x - m.plane_xy[a].x) > std::abs(m.plane_xy[b].x - m.plane_xy[a].x)) b = p;
  if (std::abs(m.plane_xy[b].x - m.plane_xy[a].x) <= 0) throw std::invalid_argument("supported nodes all on one line x = const");
  pre[3 * m.node(a, k) + 0] = 0;
  pre[3 * m.node(a, k) + 1] = 0;
  pre[3 * m.node(b, k) + 1] = 0;
}

// Thermal loads of the face panels: per panel, the temperature rise
// max(0, 1 - z / depth) under the panel's face cells (through all layers).
Eigen::SparseMatrix<double> thermal_loads(const ExtrudedMesh& m, const std::vector<IsoMaterial>& materials,
                                          const DofMap& dofs, const std::vector<int>& cell_panel, int panels,
                                          double depth) {
  std::vector<Eigen::Triplet<double>> t;
  const double z0 = m.zs.front();
  auto rise = [&](double z) { return std::max(0.0, 1.0 - (z - z0) / depth); };
  for (int c = 0; c < m.cells(); ++c) {
    if (cell_panel[c] < 0) continue;
    for (int k = 0; k < m.layers(); ++k) {
      if (rise(m.zs[k]) <= 0) break;
      const std::array<int, 8> nodes = m.element_nodes(c, k);
      std::array<Eigen::Vector3d, 8> x;
      std::array<double, 8> dT;
      for (int a = 0; a < 8; ++a) {
        x[a] = m.position(nodes[a]);
        dT[a] = rise(x[a](2));
      }
      const IsoMaterial& mat = materials[m.layer_material[k]];
      if (mat.alpha == 0) continue;
      const Eigen::Matrix<double, 24, 1> f = hex_thermal_load(x, mat, dT, ElementKind::IncompatibleModes);
      for (int a = 0; a < 8; ++a)
        for (int q = 0; q < 3; ++q) {
          const int fi = dofs.free_index[3 * nodes[a] + q];
          if (fi >= 0 && f(3 * a + q) != 0) t.emplace_back(fi, cell_panel[c], f(3 * a + q));
        }
    }
  }
  Eigen::SparseMatrix<double> F(dofs.free, panels);
  F.setFromTriplets(t.begin(), t.end());
  return F;
}

void finish_model(PanelModel& pm, const std::vector<char>& face_cell, bool with_back, double panel) {
  pm.dofs = make_dof_map(pm.prescribed);
  pm.face = make_panels(pm.mesh, face_cell, panel, pm.face_cell_panel);
  pm.F_face = panel_loads(pm.mesh, pm.dofs, pm.face_cell_panel, pm.face.panels(), false);
  pm.F_thermal = thermal_loads(pm.mesh, pm.materials, pm.dofs, pm.face_cell_panel, pm.face.panels(), pm.thermal_depth_m);
  if (with_back) {
    pm.back = make_panels(pm.mesh, std::vector<char>(pm.mesh.cells(), 1), panel, pm.back_cell_panel);
    pm.F_back = panel_loads(pm.mesh, pm.dofs, pm.back_cell_panel, pm.back.panels(), true);
  } else {
    pm.back = PanelGrid{};
    pm.back.origin_m = pm.face.origin_m;
    pm.back.panel_size_m = panel;
    pm.back_cell_panel.assign(pm.mesh.cells(), -1);
    pm.F_back.resize(pm.dofs.free, 0);
  }
}

}  // namespace

Eigen::VectorXd PanelModel::face_panel_average(const Eigen::VectorXd& u_free) const {
  Eigen::VectorXd v = F_face.transpose() * u_free;
  for (int i = 0; i < face.panels(); ++i) v[i] /= face.area_m2[i];
  return v;
}

Eigen::VectorXd PanelModel::restrict_to_free(const Eigen::VectorXd& full) const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(dofs.free);
  for (std::size_t d = 0; d < dofs.free_index.size(); ++d)
    if (dofs.free_index[d] >= 0) r[dofs.free_index[d]] = full[static_cast<Eigen::Index>(d)];
  return r;
}

int PanelModel::face_node_z_dof(int plane_node) const { return dofs.free_index[3 * mesh.node(plane_node, 0) + 2]; }

PanelModel bushing_model(const Design& d, const StructureOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw std::invalid_argument("StructureOptions: " + err);
  const BushingSpec& b = d.bushing;
  if (b.outline_m.pts.size() < 3) throw std::invalid_argument("bushing outline has fewer than 3 points");
  if (!(b.thickness_m > 0)) throw std::invalid_argument("bushing thickness must be > 0");
  if (b.materials.empty() || b.materials.front().region != "body")
    throw std::invalid_argument("bushing materials: the first must be region \"body\"");
  if (b.constraint != "lp_side" && b.constraint != "back_face")
    throw std::invalid_argument("Unknown bushing constraint \"" + b.constraint + "\". Valid constraints are: lp_side back_face");
  const GearPair pair(d.gears);
  PanelModel pm;
  pm.kind = "bushing";
  pm.materials.push_back({b.materials.front().material.youngs_modulus_pa, b.materials.front().material.poisson_ratio,
                          b.materials.front().material.thermal_expansion_per_k});
  pm.thermal_depth_m = std::isnan(o.bushing_thermal_depth_m) ? b.thickness_m : o.bushing_thermal_depth_m;
  double t_face = 0;
  for (std::size_t i = 1; i < b.materials.size(); ++i) {
    const MaterialRegion& r = b.materials[i];
    if (r.region != "face") throw std::invalid_argument("Unknown bushing material region \"" + r.region + "\". Valid regions are: body face");
    if (!(r.thickness_m > 0 && r.thickness_m < b.thickness_m))
      throw std::invalid_argument("bushing face layer thickness must be in (0, thickness)");
    if (t_face > 0) throw std::invalid_argument("at most one bushing face layer");
    t_face = r.thickness_m;
    pm.materials.push_back({r.material.youngs_modulus_pa, r.material.poisson_ratio, r.material.thermal_expansion_per_k});
  }
  for (const IsoMaterial& m : pm.materials)
    if (!(m.E > 0) || !(m.nu > -1 && m.nu < 0.5)) throw std::invalid_argument("bushing material needs E > 0 and -1 < nu < 0.5");
  int nf = 0;
  std::vector<double> zs = layer_z(b.thickness_m, t_face, o, &nf);
  std::vector<int> mat(zs.size() - 1, 0);
  for (int k = 0; k < nf; ++k) mat[k] = 1;

  Footprint fp;
  fp.outer.push_back(b.outline_m);
  const double rs = d.gears.bore_radius_m;
  if (rs > 0) {
    fp.hole_circles.push_back({pair.centre(0), rs});
    fp.hole_circles.push_back({pair.centre(1), rs});
  }
  std::vector<double> xs, ys;
  grid_lines(b.outline_m, o.element_size_m, o.element_size_m * o.panel_cells, xs, ys);
  pm.mesh = build_extruded_mesh(fp, xs, ys, zs, mat, true);

  // Supports (docs/model.md §9): back face (z = t) in z, on the LP side only
  // (y > 0 for a ccw drive gear) or everywhere; in-plane rigid motion removed.
  const ExtrudedMesh& m = pm.mesh;
  pm.prescribed.assign(3 * static_cast<std::size_t>(m.nodes()), std::numeric_limits<double>::quiet_NaN());
  const int kb = m.layers();
  const double lp_sign = pair.rotation_sign() > 0 ? 1.0 : -1.0;
  std::vector<int> supported;
  for (int p = 0; p < m.plane_nodes(); ++p) {
    // the closed LP half y >= 0: the support's edge lies exactly on the line
    // of centres at every resolution (nodes there, up to rounding, are held)
    const bool on = b.constraint == "back_face" || lp_sign * m.plane_xy[p].y > -1e-6 * o.element_size_m;
    if (!on) continue;
    pm.prescribed[3 * m.node(p, kb) + 2] = 0;
    supported.push_back(p);
  }
  Vec2 anchor{0, 0};
  for (int p : supported) anchor = anchor + m.plane_xy[p] * (1.0 / supported.size());
  fix_in_plane(m, supported, kb, anchor, pm.prescribed);
  finish_model(pm, std::vector<char>(m.cells(), 1), true, o.element_size_m * o.panel_cells);
  return pm;
}

PanelModel gear_model(const Design& d, const StructureOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw std::invalid_argument("StructureOptions: " + err);
  const GearSpec& g = d.gears;
  if (!(g.face_width_m > 0)) throw std::invalid_argument("gear face width must be > 0");
  if (!(g.material.youngs_modulus_pa > 0) || !(g.material.poisson_ratio > -1 && g.material.poisson_ratio < 0.5))
    throw std::invalid_argument("gear material needs E > 0 and -1 < nu < 0.5");
  const Gear gear(g);
  PanelModel pm;
  pm.kind = "gear";
  pm.materials.push_back({g.material.youngs_modulus_pa, g.material.poisson_ratio, g.material.thermal_expansion_per_k});
  pm.thermal_depth_m = std::isnan(o.gear_thermal_depth_m) ? g.module_m : o.gear_thermal_depth_m;
  int nf = 0;
  // Half the face width, face at z = 0, mid-face plane at z = b / 2.
  std::vector<double> zs = layer_z(0.5 * g.face_width_m, 0, o, &nf);
  Footprint fp;
  fp.outer.push_back(gear.outline_polygon(24));
  const double panel = o.element_size_m * o.panel_cells;
  double h = o.element_size_m;
  if (o.gear_cells_per_module > 0 && g.module_m / o.gear_cells_per_module < h)
    h = panel / std::ceil(panel / (g.module_m / o.gear_cells_per_module) - 1e-9);
  std::vector<double> xs, ys;
  grid_lines(fp.outer.front(), h, panel, xs, ys);
  pm.mesh = build_extruded_mesh(fp, xs, ys, zs, std::vector<int>(zs.size() - 1, 0), true);
  const ExtrudedMesh& m = pm.mesh;
  pm.prescribed.assign(3 * static_cast<std::size_t>(m.nodes()), std::numeric_limits<double>::quiet_NaN());
  const int km = m.layers();
  std::vector<int> all(m.plane_nodes());
  for (int p = 0; p < m.plane_nodes(); ++p) {
    all[p] = p;
    pm.prescribed[3 * m.node(p, km) + 2] = 0;  // mid-face symmetry
  }
  fix_in_plane(m, all, km, {0, 0}, pm.prescribed);
  // The lateral face is the annulus r > r_s (the shaft continues inside it).
  std::vector<char> face(m.cells(), 0);
  for (int c = 0; c < m.cells(); ++c) face[c] = m.cell_centroid(c).norm() >= gear.bore_radius();
  finish_model(pm, face, false, panel);
  return pm;
}

InfluenceMatrices compute_influence(const PanelModel& pm, const StructureOptions& o, ElementKind kind) {
  InfluenceMatrices r;
  StructureSummary& s = r.summary;
  const auto t0 = Clock::now();
  s.nodes = pm.mesh.nodes();
  s.elements = pm.mesh.elements();
  s.dofs = pm.dofs.free;
  s.face_panels = pm.face.panels();
  s.back_panels = pm.back.panels();
  const Assembly as = assemble(pm.mesh, pm.materials, kind, pm.dofs, pm.prescribed, o.threads);
  s.mesh_time_s = as.time_s;  // assembly (the mesh itself is timed by the caller)
  const auto t1 = Clock::now();
  Cholesky chol;
  std::string err;
  if (!chol.factorize(as.K, &err)) {
    s.message = err;
    return r;
  }
  s.factorization_time_s = since(t1);
  s.factor_nonzeros = chol.factor_nonzeros();
  s.factor_memory_mb = chol.factor_nonzeros() * (sizeof(double) + sizeof(int)) / 1048576.0;
  const auto t2 = Clock::now();
  const int mf = pm.face.panels(), mb = pm.back.panels();
  r.K_face.resize(mf, mf);
  r.K_back.resize(mf, mb);
  const int mt = static_cast<int>(pm.F_thermal.cols());
  r.K_thermal.resize(mf, mt);
  bool finite = true;
  std::mutex mu;
  solve_columns(chol, pm.F_face, o.rhs_block, o.threads, [&](int j0, const Eigen::MatrixXd& X) {
    if (!X.allFinite()) { std::lock_guard<std::mutex> l(mu); finite = false; return; }
    const Eigen::MatrixXd FX = pm.F_face.transpose() * X;          // mf x w
    for (int c = 0; c < X.cols(); ++c) r.K_face.col(j0 + c) = FX.col(c).cwiseQuotient(Eigen::Map<const Eigen::VectorXd>(pm.face.area_m2.data(), mf));
    if (mb > 0) {
      const Eigen::MatrixXd BX = pm.F_back.transpose() * X;        // mb x w
      for (int c = 0; c < X.cols(); ++c) r.K_back.row(j0 + c) = BX.col(c).transpose() / pm.face.area_m2[j0 + c];
    }
    if (mt > 0) {
      const Eigen::MatrixXd TX = pm.F_thermal.transpose() * X;     // mt x w
      for (int c = 0; c < X.cols(); ++c) r.K_thermal.row(j0 + c) = TX.col(c).transpose() / pm.face.area_m2[j0 + c];
    }
  });
  if (!finite) {
    s.message = "CHOLMOD solve failed";
    return r;
  }
  s.influence_time_s = since(t2);
  s.wall_time_s = since(t0);
  s.peak_memory_mb = peak_rss_mb();
  s.ok = true;
  return r;
}

}  // namespace fe

namespace {

template <class Result>
void fail(Result& r, const std::string& m) {
  r.summary.ok = false;
  r.summary.message = m;
}

}  // namespace

namespace {

// Load the matrices from the cache, or build them with the FE model and save
// them; `kind` names the cache file ("bushing", "gear"). A model without a
// back face gets an empty back grid and a zero-column K_back.
void load_or_build(const std::string& kind, const std::string& key, const StructureOptions& o,
                   fe::PanelModel (*model)(const Design&, const StructureOptions&), const Design& d,
                   PanelGrid* face, PanelGrid* back, Eigen::MatrixXd* K_face, Eigen::MatrixXd* K_back,
                   Eigen::MatrixXd* K_thermal, StructureSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&] {
    summary->wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary->peak_memory_mb = fe::peak_rss_mb();
  };
  const std::string file = structure_cache::file_for(o.cache_dir, kind, key);
  if (!file.empty() && structure_cache::load(file, key, face, back, K_face, K_back, K_thermal, summary)) {
    summary->from_cache = true;
    summary->cache_file = file;
    finish();
    return;
  }
  const fe::PanelModel pm = model(d, o);
  const double t_mesh = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fe::InfluenceMatrices im = fe::compute_influence(pm, o);
  *summary = im.summary;
  summary->mesh_time_s += t_mesh;
  if (!summary->ok) return;
  *face = pm.face;
  *back = pm.back;
  *K_face = std::move(im.K_face);
  *K_back = im.K_back.size() ? std::move(im.K_back) : Eigen::MatrixXd(K_face->rows(), 0);
  *K_thermal = std::move(im.K_thermal);
  finish();
  if (file.empty()) return;
  std::string werr;
  if (structure_cache::save(file, key, *face, *back, *K_face, *K_back, *K_thermal, *summary, &werr)) summary->cache_file = file;
  else summary->message = "cache not written: " + werr;
}

}  // namespace

BushingInfluence bushing_influence(const Design& d, const StructureOptions& o) {
  BushingInfluence out;
  std::string err;
  if (!o.IsValid(&err)) { fail(out, "StructureOptions: " + err); return out; }
  try {
    load_or_build("bushing", structure_cache::bushing_key(d, o), o, &fe::bushing_model, d, &out.face, &out.back,
                  &out.K_face, &out.K_back, &out.K_thermal, &out.summary);
  } catch (const std::exception& e) {
    fail(out, e.what());
  }
  return out;
}

GearInfluence gear_influence(const Design& d, const StructureOptions& o) {
  GearInfluence out;
  std::string err;
  if (!o.IsValid(&err)) { fail(out, "StructureOptions: " + err); return out; }
  PanelGrid no_back;
  Eigen::MatrixXd no_K;
  try {
    load_or_build("gear", structure_cache::gear_key(d, o), o, &fe::gear_model, d, &out.face, &no_back, &out.K_face,
                  &no_K, &out.K_thermal, &out.summary);
  } catch (const std::exception& e) {
    fail(out, e.what());
  }
  return out;
}

}  // namespace egm
