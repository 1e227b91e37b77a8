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
using ElementMatrix = Eigen::Matrix<double, 24, 24>;

void check_inputs(const ExtrudedMesh& mesh, const std::vector<IsoMaterial>& materials, const DofMap& dofs,
                  const std::vector<double>& prescribed) {
  const int nn = mesh.nodes();
  if (static_cast<int>(dofs.free_index.size()) != 3 * nn || static_cast<int>(prescribed.size()) != 3 * nn)
    throw std::invalid_argument("assemble: the DOF map has " + std::to_string(dofs.free_index.size()) +
                                " entries, the mesh " + std::to_string(3 * nn) + " DOFs");
  for (int mat : mesh.layer_material)
    if (mat < 0 || mat >= static_cast<int>(materials.size()))
      throw std::invalid_argument("assemble: layer material id " + std::to_string(mat) + " out of range");
}

// Plane adjacency (nodes sharing a cell), sorted.
std::vector<std::vector<int>> plane_adjacency(const ExtrudedMesh& mesh) {
  std::vector<std::vector<int>> adj(mesh.plane_nodes());
  for (const auto& q : mesh.cell_nodes)
    for (int a : q)
      for (int b : q) adj[a].push_back(b);
  for (auto& v : adj) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return adj;
}

// The stiffness on the free DOFs: its lower-triangular pattern laid out
// first, then the element matrices added colour by colour (elements of one
// colour share no node, so they add in parallel without races, and every
// entry receives its terms in the same order whatever the threads).
class StiffnessAssembly {
 public:
  StiffnessAssembly(const ExtrudedMesh& mesh, const std::vector<IsoMaterial>& materials, ElementKind kind,
                    const DofMap& dofs, const std::vector<double>& prescribed, int threads)
      : mesh_(mesh), materials_(materials), kind_(kind), fi_(dofs.free_index), nf_(dofs.free),
        prescribed_(prescribed), nl_(mesh.layers() + 1), nlay_(mesh.layers()), adj_(plane_adjacency(mesh)),
        arena_(threads > 0 ? threads : tbb::task_arena::automatic) {}

  void run(Assembly& out) {
    lay_out_pattern(out);
    out.lift = Eigen::VectorXd::Zero(nf_);
    box_matrices();
    add_elements(out);
  }

 private:
  // f(r) for the free row r of every DOF at or after DOF (n, comp) in DOF
  // order that shares an element with it.
  template <class F>
  void for_rows(int n, int comp, F&& f) const {
    const int p = n / nl_, k = n % nl_;
    for (int q : adj_[p])
      for (int kk = std::max(0, k - 1); kk <= std::min(nl_ - 1, k + 1); ++kk) {
        const int m = q * nl_ + kk;
        if (m < n) continue;
        for (int j = (m == n ? comp : 0); j < 3; ++j) {
          const int r = fi_[3 * m + j];
          if (r >= 0) f(r);
        }
      }
  }

  // Lower-triangular pattern on the free DOFs (free numbering follows DOF
  // order), values zero.
  void lay_out_pattern(Assembly& out) {
    const int nn = mesh_.nodes();
    outer_.assign(nf_ + 1, 0);
    for (int n = 0; n < nn; ++n)
      for (int c = 0; c < 3; ++c) {
        const int col = fi_[3 * n + c];
        if (col < 0) continue;
        int cnt = 0;
        for_rows(n, c, [&](int) { ++cnt; });
        outer_[col + 1] = cnt;
      }
    for (int c = 0; c < nf_; ++c) outer_[c + 1] += outer_[c];
    out.K.resize(nf_, nf_);
    out.K.resizeNonZeros(outer_[nf_]);
    std::copy(outer_.begin(), outer_.end(), out.K.outerIndexPtr());
    int* inner = out.K.innerIndexPtr();
    double* val = out.K.valuePtr();
    std::fill(val, val + outer_[nf_], 0.0);
    for (int n = 0; n < nn; ++n)
      for (int c = 0; c < 3; ++c) {
        const int col = fi_[3 * n + c];
        if (col < 0) continue;
        int pos = outer_[col];
        for_rows(n, c, [&](int r) { inner[pos++] = r; });
        std::sort(inner + outer_[col], inner + outer_[col + 1]);
      }
  }

  std::array<Eigen::Vector3d, 8> element_x(int c, int k) const {
    std::array<Eigen::Vector3d, 8> x;
    const auto ids = mesh_.element_nodes(c, k);
    for (int a = 0; a < 8; ++a) x[a] = mesh_.position(ids[a]);
    return x;
  }

  // Element matrices of undistorted boxes, shared by (dx, dy, layer), where
  // they are fewer than half the elements.
  void box_matrices() {
    using Key = std::tuple<double, double, int>;
    std::map<Key, int> box_id;
    cell_box_.assign(mesh_.cells(), -1);
    std::vector<std::pair<int, int>> box_rep;  // representative (cell, layer 0) per key without layer
    for (int c = 0; c < mesh_.cells(); ++c) {
      if (!mesh_.is_box(c)) continue;
      const int i = mesh_.cell_ij[c][0], j = mesh_.cell_ij[c][1];
      const Key key{mesh_.xs[i + 1] - mesh_.xs[i], mesh_.ys[j + 1] - mesh_.ys[j], 0};
      auto it = box_id.find(key);
      if (it == box_id.end()) {
        it = box_id.emplace(key, static_cast<int>(box_rep.size())).first;
        box_rep.push_back({c, 0});
      }
      cell_box_[c] = it->second;
    }
    use_boxes_ = box_rep.size() * static_cast<std::size_t>(nlay_) * 2 < static_cast<std::size_t>(mesh_.elements());
    if (!use_boxes_) return;
    box_K_.resize(box_rep.size() * nlay_);
    arena_.execute([&] {
      tbb::parallel_for(std::size_t(0), box_K_.size(), [&](std::size_t b) {
        const int k = static_cast<int>(b % nlay_), c = box_rep[b / nlay_].first;
        box_K_[b] = hex_stiffness(element_x(c, k), materials_[mesh_.layer_material[k]], kind_);
      });
    });
  }

  // Elements by colour (cell colour, parity of the layer): same-colour elements share no node.
  void add_elements(Assembly& out) {
    const int ncol = 1 + *std::max_element(mesh_.cell_colour.begin(), mesh_.cell_colour.end());
    std::vector<std::vector<std::pair<int, int>>> colour(2 * ncol);
    for (int c = 0; c < mesh_.cells(); ++c)
      for (int k = 0; k < nlay_; ++k) colour[2 * mesh_.cell_colour[c] + (k & 1)].push_back({c, k});
    for (const auto& list : colour) {
      arena_.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 64), [&](const tbb::blocked_range<std::size_t>& rg) {
          ElementMatrix Ke;
          for (std::size_t e = rg.begin(); e != rg.end(); ++e) {
            const auto [c, k] = list[e];
            if (use_boxes_ && cell_box_[c] >= 0) Ke = box_K_[static_cast<std::size_t>(cell_box_[c]) * nlay_ + k];
            else Ke = hex_stiffness(element_x(c, k), materials_[mesh_.layer_material[k]], kind_);
            add_element(Ke, mesh_.element_nodes(c, k), out);
          }
        });
      });
    }
  }

  // Element (nodes ids) into K's lower triangle; its columns of prescribed
  // non-zero DOFs into the lift.
  void add_element(const ElementMatrix& Ke, const std::array<int, 8>& ids, Assembly& out) const {
    const int* inner = out.K.innerIndexPtr();
    double* val = out.K.valuePtr();
    int f[24];
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) f[3 * a + i] = fi_[3 * ids[a] + i];
    for (int q = 0; q < 24; ++q) {      // column
      const int cq = f[q];
      if (cq < 0) {
        const double uq = prescribed_[3 * ids[q / 3] + q % 3];
        if (uq != 0)
          for (int p = 0; p < 24; ++p)
            if (f[p] >= 0) out.lift[f[p]] -= Ke(p, q) * uq;
        continue;
      }
      const int* b = inner + outer_[cq];
      const int* e_ = inner + outer_[cq + 1];
      for (int p = 0; p < 24; ++p) {    // row
        const int rp = f[p];
        if (rp < cq) continue;
        const int* it = std::lower_bound(b, e_, rp);
        val[it - inner] += Ke(p, q);
      }
    }
  }

  const ExtrudedMesh& mesh_;
  const std::vector<IsoMaterial>& materials_;
  const ElementKind kind_;
  const std::vector<int>& fi_;   // DOF -> free id or -1
  const int nf_;                 // free DOFs
  const std::vector<double>& prescribed_;
  const int nl_, nlay_;          // node layers, element layers
  const std::vector<std::vector<int>> adj_;
  tbb::task_arena arena_;
  std::vector<int> outer_;       // K's column starts
  std::vector<int> cell_box_;    // cell -> its box matrix's key id or -1
  std::vector<ElementMatrix> box_K_;
  bool use_boxes_ = false;
};

}  // namespace

Assembly assemble(const ExtrudedMesh& mesh, const std::vector<IsoMaterial>& materials, ElementKind kind,
                  const DofMap& dofs, const std::vector<double>& prescribed, int threads) {
  const auto t0 = Clock::now();
  check_inputs(mesh, materials, dofs, prescribed);
  Assembly out;
  StiffnessAssembly(mesh, materials, kind, dofs, prescribed, threads).run(out);
  out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace egm::fe
