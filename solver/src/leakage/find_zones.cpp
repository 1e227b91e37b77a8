// The zones of one level of the zoom (leakage/refinement.hpp, docs/model.md §7).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "leakage/refinement.hpp"

namespace egm::zoom {

namespace {

// A zone's rows as a mask over the grid's theta rows.
struct RowBox {
  int i0, i1;
  std::vector<char> rows;
};

// The shortest run of rows covering the mask, (j0, nj): an arc if periodic.
std::pair<int, int> covering_rows(const std::vector<char>& rows, bool periodic) {
  const int ny = static_cast<int>(rows.size());
  if (!periodic) {
    int lo = ny, hi = -1;
    for (int k = 0; k < ny; ++k)
      if (rows[k]) { lo = std::min(lo, k); hi = k; }
    return hi < 0 ? std::pair<int, int>{0, 0} : std::pair<int, int>{lo, hi - lo + 1};
  }
  int best_gap = 0, gap_end = -1, run = 0;  // the longest run of empty rows (circular)
  for (int k = 0; k < 2 * ny; ++k) {
    if (!rows[k % ny]) {
      if (++run > best_gap && run <= ny) { best_gap = run; gap_end = k % ny; }
    } else {
      run = 0;
    }
  }
  if (best_gap == 0) return {0, ny};
  return {(gap_end + 1) % ny, ny - best_gap};
}

// The box's rows made the shortest run covering them.
void fill_covering_rows(RowBox& b, bool periodic) {
  const int ny = static_cast<int>(b.rows.size());
  const auto [j0, nj] = covering_rows(b.rows, periodic);
  std::fill(b.rows.begin(), b.rows.end(), 0);
  for (int k = 0; k < nj; ++k) b.rows[(j0 + k) % ny] = 1;
}

bool overlap(const RowBox& a, const RowBox& b) {
  if (a.i1 < b.i0 || b.i1 < a.i0) return false;
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    if (a.rows[k] && b.rows[k]) return true;
  return false;
}

// The zones of one level (docs/model.md §7): the cells flagged, grown by the
// margin, their connected parts as boxes, merged while two overlap.
class ZoneFinder {
 public:
  ZoneFinder(const Context& X, const Level& L)
      : X_(X), gg_(L.gg), pr_(L.pr), G_(L.gg.grid), nx_(G_.n_xi()), ny_(G_.n_eta), periodic_(G_.periodic_eta) {}

  std::vector<ZoomZone> run() const {
    const std::vector<char> grown = grown_by_margin(flagged_cells());
    std::vector<RowBox> boxes = connected_boxes(grown);
    merge_overlapping(boxes);
    std::vector<ZoomZone> zones;
    for (const RowBox& b : boxes) {
      const auto [j0, nj] = covering_rows(b.rows, periodic_);
      zones.push_back({b.i0, b.i1, j0, nj});
    }
    return zones;
  }

 private:
  int row(int j) const { return periodic_ ? ((j % ny_) + ny_) % ny_ : j; }

  // The cells where two Dirichlet values that differ meet with film there.
  std::vector<char> flagged_cells() const {
    const GapClassifier classify(X_.d, X_.pair, gg_);
    std::vector<char> flag(G_.cells(), 0);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        bool film = false;  // a film cell in the 3x3 block
        if (!pressure_jump(i, j, &film)) continue;
        if (film || film_inside(classify, i, j)) flag[G_.index(i, j)] = 1;
      }
    return flag;
  }

  // Two Dirichlet values that differ, among the 3x3 cells' patches around
  // (i, j) and the tip faces beside them. (A tip face's pressure passes
  // linearly into its tooth spaces' at the tip's ends: it is compared only
  // with a groove's or the uncovered part's.) *film: a film cell among them.
  bool pressure_jump(int i, int j, bool* film) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    double tip_lo = lo, tip_hi = -lo;
    bool other_patch = false;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int ii = i + di, jj = row(j + dj);
        if (ii < 0 || ii >= nx_ || jj < 0 || jj >= ny_) continue;
        const int c = G_.index(ii, jj);
        const int l = pr_.cell_patch[c];
        if (l == kFilmCell) {
          *film = true;
          if (ii == nx_ - 1 && pr_.edge_xi_hi[jj] == GapGrid::kTip) {  // (a level's virtual edge is no tip)
            const double pt = edge_pressure(pr_, c, 1);
            if (!std::isnan(pt)) { tip_lo = std::min(tip_lo, pt); tip_hi = std::max(tip_hi, pt); }
          }
          continue;
        }
        if (l < 0) continue;
        if (l < gg_.space_patch(0) || l >= gg_.space_patch(gg_.teeth)) other_patch = true;
        lo = std::min(lo, pr_.patch_pressure_pa[l]);
        hi = std::max(hi, pr_.patch_pressure_pa[l]);
      }
    if (other_patch) { lo = std::min(lo, tip_lo); hi = std::max(hi, tip_hi); }
    return hi - lo > X_.pressure_jump_pa;
  }

  // Film at one of the factor x factor sample points of cell (i, j).
  bool film_inside(const GapClassifier& classify, int i, int j) const {
    const int f = X_.zo.factor;
    for (int a = 0; a < f; ++a)
      for (int b = 0; b < f; ++b) {
        const double r = G_.xi_faces[i] + (a + 0.5) / f * G_.d_xi(i);
        const double t = G_.eta0 + (j + (b + 0.5) / f) * G_.d_eta();
        if (classify(r, t) == GapGrid::kFilm) return true;
      }
    return false;
  }

  std::vector<char> grown_by_margin(const std::vector<char>& flag) const {
    std::vector<char> grown(G_.cells(), 0);
    const int m = X_.zo.margin;
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        if (!flag[G_.index(i, j)]) continue;
        for (int dj = -m; dj <= m; ++dj)
          for (int di = -m; di <= m; ++di) {
            const int ii = i + di, jj = row(j + dj);
            if (ii >= 0 && ii < nx_ && jj >= 0 && jj < ny_) grown[G_.index(ii, jj)] = 1;
          }
      }
    return grown;
  }

  // The connected parts (4-neighbours) of the marked cells, each as a box
  // whose rows are the shortest run covering the part's.
  std::vector<RowBox> connected_boxes(const std::vector<char>& marked) const {
    std::vector<RowBox> boxes;
    std::vector<char> seen(G_.cells(), 0);
    for (int c0 = 0; c0 < G_.cells(); ++c0) {
      if (!marked[c0] || seen[c0]) continue;
      RowBox b{nx_, -1, std::vector<char>(ny_, 0)};
      std::deque<int> q{c0};
      seen[c0] = 1;
      while (!q.empty()) {
        const int c = q.front();
        q.pop_front();
        b.i0 = std::min(b.i0, c % nx_);
        b.i1 = std::max(b.i1, c % nx_);
        b.rows[c / nx_] = 1;
        for (int s = 0; s < 4; ++s) {
          const int n = G_.neighbour(c, s);
          if (n >= 0 && marked[n] && !seen[n]) { seen[n] = 1; q.push_back(n); }
        }
      }
      boxes.push_back(std::move(b));
    }
    for (RowBox& b : boxes) fill_covering_rows(b, periodic_);
    return boxes;
  }

  void merge_overlapping(std::vector<RowBox>& boxes) const {
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t a = 0; a < boxes.size() && !merged; ++a)
        for (std::size_t b = a + 1; b < boxes.size() && !merged; ++b)
          if (overlap(boxes[a], boxes[b])) {
            boxes[a].i0 = std::min(boxes[a].i0, boxes[b].i0);
            boxes[a].i1 = std::max(boxes[a].i1, boxes[b].i1);
            for (int k = 0; k < ny_; ++k) boxes[a].rows[k] |= boxes[b].rows[k];
            fill_covering_rows(boxes[a], periodic_);
            boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(b));
            merged = true;
          }
    }
  }

  const Context& X_;
  const GapGrid& gg_;
  const FilmProblem& pr_;
  const StructuredGrid& G_;
  const int nx_, ny_;
  const bool periodic_;
};

}  // namespace

std::vector<ZoomZone> find_zones(const Context& X, const Level& L) { return ZoneFinder(X, L).run(); }

}  // namespace egm::zoom
