// Sparse assembly of the extruded hexahedral mesh's stiffness on its free DOFs
// (fe.hpp, docs/model.md §9).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "structure/fe.hpp"

namespace egm::fe {

DofMap make_dof_map(const std::vector<double>& prescribed) {
  DofMap m;
  m.free_index.assign(prescribed.size(), -1);
  for (std::size_t d = 0; d < prescribed.size(); ++d)
    if (std::isnan(prescribed[d])) m.free_index[d] = m.free++;
  return m;
}

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

Assembly assemble(const ExtrudedMesh& mesh, const std::vector<IsoMaterial>& materials, ElementKind kind,
                  const DofMap& dofs, const std::vector<double>& prescribed, int threads) {
  const auto t0 = Clock::now();
  const int nl = mesh.layers() + 1, np = mesh.plane_nodes(), nn = mesh.nodes();
  if (static_cast<int>(dofs.free_index.size()) != 3 * nn || static_cast<int>(prescribed.size()) != 3 * nn)
    throw std::invalid_argument("assemble: the DOF map has " + std::to_string(dofs.free_index.size()) +
                                " entries, the mesh " + std::to_string(3 * nn) + " DOFs");
  for (int mat : mesh.layer_material)
    if (mat < 0 || mat >= static_cast<int>(materials.size()))
      throw std::invalid_argument("assemble: layer material id " + std::to_string(mat) + " out of range");

  // Plane adjacency (nodes sharing a cell), sorted.
  std::vector<std::vector<int>> adj(np);
  for (const auto& q : mesh.cell_nodes)
    for (int a : q)
      for (int b : q) adj[a].push_back(b);
  for (auto& v : adj) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  // Lower-triangular pattern on the free DOFs (free numbering follows DOF order).
  const int nf = dofs.free;
  const std::vector<int>& fi = dofs.free_index;
  std::vector<int> outer(nf + 1, 0);
  auto for_rows = [&](int n, int comp, auto&& f) {
    const int p = n / nl, k = n % nl;
    for (int q : adj[p])
      for (int kk = std::max(0, k - 1); kk <= std::min(nl - 1, k + 1); ++kk) {
        const int m = q * nl + kk;
        if (m < n) continue;
        for (int j = (m == n ? comp : 0); j < 3; ++j) {
          const int r = fi[3 * m + j];
          if (r >= 0) f(r);
        }
      }
  };
  for (int n = 0; n < nn; ++n)
    for (int c = 0; c < 3; ++c) {
      const int col = fi[3 * n + c];
      if (col < 0) continue;
      int cnt = 0;
      for_rows(n, c, [&](int) { ++cnt; });
      outer[col + 1] = cnt;
    }
  for (int c = 0; c < nf; ++c) outer[c + 1] += outer[c];
  Assembly out;
  out.K.resize(nf, nf);
  out.K.resizeNonZeros(outer[nf]);
  std::copy(outer.begin(), outer.end(), out.K.outerIndexPtr());
  int* inner = out.K.innerIndexPtr();
  double* val = out.K.valuePtr();
  std::fill(val, val + outer[nf], 0.0);
  for (int n = 0; n < nn; ++n)
    for (int c = 0; c < 3; ++c) {
      const int col = fi[3 * n + c];
      if (col < 0) continue;
      int pos = outer[col];
      for_rows(n, c, [&](int r) { inner[pos++] = r; });
      std::sort(inner + outer[col], inner + outer[col + 1]);
    }
  out.lift = Eigen::VectorXd::Zero(nf);

  // Element matrices of undistorted boxes, shared by (dx, dy, layer).
  auto element_x = [&](int c, int k) {
    std::array<Eigen::Vector3d, 8> x;
    const auto ids = mesh.element_nodes(c, k);
    for (int a = 0; a < 8; ++a) x[a] = mesh.position(ids[a]);
    return x;
  };
  using Key = std::tuple<double, double, int>;
  std::map<Key, int> box_id;
  std::vector<int> cell_box(mesh.cells(), -1);
  std::vector<std::pair<int, int>> box_rep;  // representative (cell, layer 0) per key without layer
  for (int c = 0; c < mesh.cells(); ++c) {
    if (!mesh.is_box(c)) continue;
    const int i = mesh.cell_ij[c][0], j = mesh.cell_ij[c][1];
    const Key key{mesh.xs[i + 1] - mesh.xs[i], mesh.ys[j + 1] - mesh.ys[j], 0};
    auto it = box_id.find(key);
    if (it == box_id.end()) {
      it = box_id.emplace(key, static_cast<int>(box_rep.size())).first;
      box_rep.push_back({c, 0});
    }
    cell_box[c] = it->second;
  }
  const int nlay = mesh.layers();
  const bool use_boxes = box_rep.size() * static_cast<std::size_t>(nlay) * 2 < static_cast<std::size_t>(mesh.elements());
  std::vector<Eigen::Matrix<double, 24, 24>> box_K;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  if (use_boxes) {
    box_K.resize(box_rep.size() * nlay);
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), box_K.size(), [&](std::size_t b) {
        const int k = static_cast<int>(b % nlay), c = box_rep[b / nlay].first;
        box_K[b] = hex_stiffness(element_x(c, k), materials[mesh.layer_material[k]], kind);
      });
    });
  }

  // Elements by colour (cell colour, parity of the layer): same-colour elements share no node.
  const int ncol = 1 + *std::max_element(mesh.cell_colour.begin(), mesh.cell_colour.end());
  std::vector<std::vector<std::pair<int, int>>> colour(2 * ncol);
  for (int c = 0; c < mesh.cells(); ++c)
    for (int k = 0; k < nlay; ++k) colour[2 * mesh.cell_colour[c] + (k & 1)].push_back({c, k});
  for (const auto& list : colour) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 64), [&](const tbb::blocked_range<std::size_t>& rg) {
        Eigen::Matrix<double, 24, 24> Ke;
        for (std::size_t e = rg.begin(); e != rg.end(); ++e) {
          const auto [c, k] = list[e];
          if (use_boxes && cell_box[c] >= 0) Ke = box_K[static_cast<std::size_t>(cell_box[c]) * nlay + k];
          else Ke = hex_stiffness(element_x(c, k), materials[mesh.layer_material[k]], kind);
          const auto ids = mesh.element_nodes(c, k);
          int f[24];
          for (int a = 0; a < 8; ++a)
            for (int i = 0; i < 3; ++i) f[3 * a + i] = fi[3 * ids[a] + i];
          for (int q = 0; q < 24; ++q) {      // column
            const int cq = f[q];
            if (cq < 0) {
              const double uq = prescribed[3 * ids[q / 3] + q % 3];
              if (uq != 0)
                for (int p = 0; p < 24; ++p)
                  if (f[p] >= 0) out.lift[f[p]] -= Ke(p, q) * uq;
              continue;
            }
            const int* b = inner + outer[cq];
            const int* e_ = inner + outer[cq + 1];
            for (int p = 0; p < 24; ++p) {    // row
              const int rp = f[p];
              if (rp < cq) continue;
              const int* it = std::lower_bound(b, e_, rp);
              val[it - inner] += Ke(p, q);
            }
          }
        }
      });
    });
  }
  out.time_in_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace egm::fe
