// The JFO Newton system's pattern: see jfo_pattern.hpp.
#include "cavitation/jfo_pattern.hpp"

namespace egm::cavitation {

JfoPattern::JfoPattern(const std::vector<std::pair<int, int>>& faces, int nu) : start(nu + 1, 0) {
  for (const auto& [a, b] : faces) { ++start[a + 1]; ++start[b + 1]; }
  for (int u = 0; u < nu; ++u) start[u + 1] += start[u];
  adj.resize(start[nu]);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < faces.size(); ++k) {
      const auto [a, b] = faces[k];
      adj[fill[a]++] = {b, static_cast<int>(k)};
      adj[fill[b]++] = {a, static_cast<int>(k)};
    }
  }
  for (int u = 0; u < nu; ++u)  // (a few each: insertion sort)
    for (int q = start[u] + 1; q < start[u + 1]; ++q)
      for (int r = q; r > start[u] && adj[r] < adj[r - 1]; --r) std::swap(adj[r], adj[r - 1]);
  j_face.resize(faces.size());
  l_face.resize(faces.size());
  j_diag.resize(nu);
  l_diag.resize(nu);
  // at most: the diagonal and every neighbour (fewer with repeated faces)
  J.resize(nu, nu);
  J.resizeNonZeros(nu + static_cast<Eigen::Index>(adj.size()));
  L.resize(nu, nu);
  L.resizeNonZeros(nu + static_cast<Eigen::Index>(faces.size()));
  int *jo = J.outerIndexPtr(), *ji = J.innerIndexPtr(), *lo = L.outerIndexPtr(), *li = L.innerIndexPtr();
  int jn = 0, ln = 0;  // entries so far (the next one's slot)
  for (int u = 0; u < nu; ++u) {
    jo[u] = jn;
    lo[u] = ln;
    bool diag = false;
    auto put_diag = [&] {
      ji[jn] = u; j_diag[u] = jn++;
      li[ln] = u; l_diag[u] = ln++;
      diag = true;
    };
    for (int q = start[u]; q < start[u + 1]; ++q) {
      const auto [v, k] = adj[q];
      if (!diag && v > u) put_diag();
      const bool again = q > start[u] && adj[q - 1].first == v;  // a second face to the same neighbour
      if (!again) ji[jn++] = v;
      if (!again && v > u) li[ln++] = v;
      j_face[k][faces[k].first == u ? 1 : 0] = jn - 1;  // column u holds (v, u): (b,a) if u = a
      if (v > u) l_face[k] = ln - 1;
    }
    if (!diag) put_diag();
  }
  jo[nu] = jn;
  lo[nu] = ln;
  J.resizeNonZeros(jn);
  L.resizeNonZeros(ln);
}

}  // namespace egm::cavitation
