// The zones of one level of the zoom (leakage/refinement.hpp, docs/model.md §7).
#include <algorithm>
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

}  // namespace

std::vector<ZoomZone> find_zones(const Context& X, const Level& L) {
  const GapGrid& gg = L.gg;
  const FilmProblem& pr = L.pr;
  const StructuredGrid& G = gg.grid;
  const int nx = G.n_xi(), ny = G.n_eta, f = X.zo.factor;
  const bool per = G.periodic_eta;
  auto row = [&](int j) { return per ? ((j % ny) + ny) % ny : j; };
  const GapClassifier classify(X.d, X.pair, gg);
  std::vector<char> flag(G.cells(), 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      // two Dirichlet values that differ, among the 3x3 cells' patches and
      // the tip faces beside them, and film there. (A tip face's pressure
      // passes linearly into its tooth spaces' at the tip's ends: it is
      // compared only with a groove's or the uncovered part's.)
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      double tip_lo = lo, tip_hi = -lo;
      bool film = false, other_patch = false;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ii = i + di, jj = row(j + dj);
          if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) continue;
          const int c = G.index(ii, jj);
          const int l = pr.cell_patch[c];
          if (l == kFilmCell) {
            film = true;
            if (ii == nx - 1 && pr.edge_xi_hi[jj] == GapGrid::kTip) {  // (a level's virtual edge is no tip)
              const double pt = edge_pressure(pr, c, 1);
              if (!std::isnan(pt)) { tip_lo = std::min(tip_lo, pt); tip_hi = std::max(tip_hi, pt); }
            }
            continue;
          }
          if (l < 0) continue;
          if (l < gg.space_patch(0) || l >= gg.space_patch(gg.teeth)) other_patch = true;
          lo = std::min(lo, pr.patch_pressure_pa[l]);
          hi = std::max(hi, pr.patch_pressure_pa[l]);
        }
      if (other_patch) { lo = std::min(lo, tip_lo); hi = std::max(hi, tip_hi); }
      if (!(hi - lo > X.pressure_jump_pa)) continue;
      for (int a = 0; a < f && !film; ++a)
        for (int b = 0; b < f && !film; ++b) {
          const double r = G.xi_faces[i] + (a + 0.5) / f * G.d_xi(i);
          const double t = G.eta0 + (j + (b + 0.5) / f) * G.d_eta();
          film = classify(r, t) == GapGrid::kFilm;
        }
      if (film) flag[G.index(i, j)] = 1;
    }
  // grown by the margin
  std::vector<char> grown(G.cells(), 0);
  const int m = X.zo.margin;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!flag[G.index(i, j)]) continue;
      for (int dj = -m; dj <= m; ++dj)
        for (int di = -m; di <= m; ++di) {
          const int ii = i + di, jj = row(j + dj);
          if (ii >= 0 && ii < nx && jj >= 0 && jj < ny) grown[G.index(ii, jj)] = 1;
        }
    }
  // connected parts (4-neighbours), each as a box; merged while two overlap
  std::vector<RowBox> boxes;
  std::vector<char> seen(G.cells(), 0);
  for (int c0 = 0; c0 < G.cells(); ++c0) {
    if (!grown[c0] || seen[c0]) continue;
    RowBox b{nx, -1, std::vector<char>(ny, 0)};
    std::deque<int> q{c0};
    seen[c0] = 1;
    while (!q.empty()) {
      const int c = q.front();
      q.pop_front();
      b.i0 = std::min(b.i0, c % nx);
      b.i1 = std::max(b.i1, c % nx);
      b.rows[c / nx] = 1;
      for (int s = 0; s < 4; ++s) {
        const int n = G.neighbour(c, s);
        if (n >= 0 && grown[n] && !seen[n]) { seen[n] = 1; q.push_back(n); }
      }
    }
    boxes.push_back(std::move(b));
  }
  auto fill = [&](RowBox& b) {
    const auto [j0, nj] = covering_rows(b.rows, per);
    std::fill(b.rows.begin(), b.rows.end(), 0);
    for (int k = 0; k < nj; ++k) b.rows[(j0 + k) % ny] = 1;
  };
  auto overlap = [](const RowBox& a, const RowBox& b) {
    if (a.i1 < b.i0 || b.i1 < a.i0) return false;
    for (std::size_t k = 0; k < a.rows.size(); ++k)
      if (a.rows[k] && b.rows[k]) return true;
    return false;
  };
  for (RowBox& b : boxes) fill(b);
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t a = 0; a < boxes.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < boxes.size() && !merged; ++b)
        if (overlap(boxes[a], boxes[b])) {
          boxes[a].i0 = std::min(boxes[a].i0, boxes[b].i0);
          boxes[a].i1 = std::max(boxes[a].i1, boxes[b].i1);
          for (int k = 0; k < ny; ++k) boxes[a].rows[k] |= boxes[b].rows[k];
          fill(boxes[a]);
          boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  std::vector<ZoomZone> zones;
  for (const RowBox& b : boxes) {
    const auto [j0, nj] = covering_rows(b.rows, per);
    zones.push_back({b.i0, b.i1, j0, nj});
  }
  return zones;
}

}  // namespace egm::zoom
