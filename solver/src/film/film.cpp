// Average-flow Reynolds solver: see egm/film.hpp for the equation and method.
#include "egm/film.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <malloc.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "egm/flow_factors.hpp"

namespace egm {

bool FilmOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (max_picard_iterations < 1) return bad("max_picard_iterations must be >= 1");
  if (max_newton_iterations < 1) return bad("max_newton_iterations must be >= 1");
  if (jfo_row_update_limit < 0) return bad("jfo_row_update_limit must be >= 0");
  if (!(newton_tolerance > 0)) return bad("newton_tolerance must be > 0");
  if (max_clamp_iterations < 1) return bad("max_clamp_iterations must be >= 1");
  if (!(picard_tolerance > 0)) return bad("picard_tolerance must be > 0");
  if (!(cg_relative_tolerance > 0 && cg_relative_tolerance < 1)) return bad("cg_relative_tolerance must be in (0, 1)");
  if (cg_max_iterations < 1) return bad("cg_max_iterations must be >= 1");
  if (!(h_floor_m > 0)) return bad("h_floor_m must be > 0");
  if (!(h_floor_sigma_fraction >= 0)) return bad("h_floor_sigma_fraction must be >= 0");
  return true;
}

std::string FilmSummary::BriefReport() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "film solve: %s, %d unknowns, %d Picard, %d linear, %d cavitation iterations, %d cavitated cells, "
                "residual %.2e, %.2f ms%s%s",
                to_string(status), unknowns, picard_iterations, linear_iterations, newton_iterations, cavitated_cells,
                residual, wall_time_in_seconds * 1e3, message.empty() ? "" : ": ", message.c_str());
  return b;
}

FilmProblem FilmProblem::all_film(const StructuredGrid& g, const Fluid& f, double h) {
  FilmProblem p;
  p.grid = &g;
  p.cell_patch.assign(g.cells(), kFilmCell);
  p.edge_xi_lo.assign(g.n_eta, kWallCell);
  p.edge_xi_hi.assign(g.n_eta, kWallCell);
  p.edge_eta_lo.assign(g.n_xi(), kWallCell);
  p.edge_eta_hi.assign(g.n_xi(), kWallCell);
  p.h_m.assign(g.cells(), h);
  p.fluid = f;
  return p;
}

std::string FilmProblem::check() const {
  if (!grid) return "no grid";
  const std::size_t n = grid->cells();
  if (grid->n_xi() < 1 || grid->n_eta < 1) return "empty grid";
  if (cell_patch.size() != n) return "cell_patch has " + std::to_string(cell_patch.size()) + " entries, grid has " + std::to_string(n) + " cells";
  if (h_m.size() != n) return "h_m has " + std::to_string(h_m.size()) + " entries, grid has " + std::to_string(n) + " cells";
  for (auto* v : {&dhdt_m_per_s, &u_xi_m_per_s, &u_eta_m_per_s})
    if (!v->empty() && v->size() != n) return "a per-cell field (dhdt/u_xi/u_eta) has the wrong size";
  if (edge_xi_lo.size() != static_cast<std::size_t>(grid->n_eta) || edge_xi_hi.size() != static_cast<std::size_t>(grid->n_eta))
    return "edge_xi_lo/hi need n_eta entries";
  if (!grid->periodic_eta && (edge_eta_lo.size() != static_cast<std::size_t>(grid->n_xi()) ||
                              edge_eta_hi.size() != static_cast<std::size_t>(grid->n_xi())))
    return "edge_eta_lo/hi need n_xi entries";
  if (!boundary_fraction.empty() && boundary_fraction.size() != 4 * n) return "boundary_fraction needs 4 entries per cell";
  if (!edge_xi_hi_pressure_pa.empty() && edge_xi_hi_pressure_pa.size() != static_cast<std::size_t>(grid->n_eta))
    return "edge_xi_hi_pressure_pa needs n_eta entries";
  const int np = static_cast<int>(patch_pressure_pa.size());
  auto ok_label = [&](int l) { return l == kWallCell || (l >= 0 && l < np) || l == kFilmCell; };
  for (int l : cell_patch) if (!ok_label(l)) return "cell label " + std::to_string(l) + " is not a patch (have " + std::to_string(np) + ")";
  for (const auto* e : {&edge_xi_lo, &edge_xi_hi, &edge_eta_lo, &edge_eta_hi})
    for (int l : *e) if (l == kFilmCell || !ok_label(l)) return "edge label " + std::to_string(l) + " is not a patch or wall";
  for (double p : patch_pressure_pa) if (!std::isfinite(p)) return "non-finite patch pressure";
  for (std::size_t c = 0; c < n; ++c)
    if (cell_patch[c] == kFilmCell && !std::isfinite(h_m[c])) return "non-finite film thickness at cell " + std::to_string(c);
  if (!(temperature_k > 0)) return "temperature must be > 0 K";
  if (!temperature_k_cell.empty()) {
    if (temperature_k_cell.size() != n) return "temperature_k_cell has " + std::to_string(temperature_k_cell.size()) + " entries, grid has " + std::to_string(n) + " cells";
    for (double t : temperature_k_cell) if (!(t > 0) || !std::isfinite(t)) return "temperature_k_cell: non-positive or non-finite temperature";
  }
  if (sigma1_m < 0 || sigma2_m < 0) return "roughness must be >= 0";
  return "";
}

double FilmProblem::film_area(int c) const {
  const StructuredGrid& G = *grid;
  const double cell = G.area(c % G.n_xi());
  if (boundary_fraction.empty()) return cell;
  double a = cell;
  for (int s = 0; s < 4; ++s) {
    const double f = boundary_fraction[4 * static_cast<std::size_t>(c) + s];
    if (!std::isnan(f)) a += cut_strip_area(G, c, s, f);
  }
  // Each side's strip is taken on its own: where the boundary cuts deep into
  // a cell from two or three sides the strips can remove more than the cell
  // (a few cells of a tooth's corner per pitch, down to -0.35 of the cell).
  // A negative area would turn the cell's storage, shear and heat sources
  // over (its film temperature fell below 0 K at Case 1B 100 bar 500 rpm);
  // such a cell keeps kMinFilmAreaFraction of its own area.
  return std::max(a, kMinFilmAreaFraction * cell);
}

FilmThicknessRange film_thickness_range(const FilmProblem& pr, const std::vector<double>& held) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();
  FilmThicknessRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  auto film = [&](int c) { return c >= 0 && pr.cell_patch[c] == kFilmCell; };
  for (int c = 0; c < G.cells(); ++c) {
    if (!film(c)) continue;
    const double h = pr.h_m[c];
    r.min_m = std::min(r.min_m, h);
    r.max_m = std::max(r.max_m, h);
    const int i = c % nx;
    double delta[4];  // per side: the extrapolated change to the boundary, NaN where none
    for (int side = 0; side < 4; ++side) {
      delta[side] = std::numeric_limits<double>::quiet_NaN();
      // the neighbour across `side` and across the opposite side (-1: none),
      // and the centre-to-centre distances to them
      const int nb = G.neighbour(c, side), op = G.neighbour(c, side ^ 1);
      double d_nb, d_op, d_face;  // d_face: centre to the shared face (or the domain's edge)
      if (side < 2) {
        d_nb = nb >= 0 ? 0.5 * (G.d_xi(i) + G.d_xi(nb % nx)) : 0.0;
        d_op = op >= 0 ? 0.5 * (G.d_xi(i) + G.d_xi(op % nx)) : 0.0;
        d_face = 0.5 * G.d_xi(i);
      } else {
        d_nb = d_op = G.eta_spacing(i);
        d_face = 0.5 * G.eta_spacing(i);
      }
      if (film(nb) || !film(op)) continue;  // not a boundary face, or nothing to extrapolate from
      double dP = d_face;  // the centre to the boundary
      if (nb >= 0 && !pr.boundary_fraction.empty()) {
        const double bf = pr.boundary_fraction[4 * static_cast<std::size_t>(c) + side];
        if (!std::isnan(bf)) dP = bf * d_nb;
      }
      const double dh = pr.h_m[c] - pr.h_m[op] - (held.empty() ? 0.0 : held[c] - held[op]);
      delta[side] = dh * dP / d_op;  // (dh: the extrapolated part's difference)
      r.min_m = std::min(r.min_m, h + delta[side]);
      r.max_m = std::max(r.max_m, h + delta[side]);
    }
    // a corner of the film (boundaries across a xi side and an eta side): both
    for (int sx = 0; sx < 2; ++sx)
      for (int se = 2; se < 4; ++se)
        if (!std::isnan(delta[sx]) && !std::isnan(delta[se])) {
          r.min_m = std::min(r.min_m, h + delta[sx] + delta[se]);
          r.max_m = std::max(r.max_m, h + delta[sx] + delta[se]);
        }
  }
  return r;
}

namespace {

// The Newton and Schur work arrays of the cavitation solver are tens of MB,
// allocated and freed at every iteration; with glibc's defaults each one is a
// fresh mmap whose pages the kernel zeroes (measured: a third of a JFO
// evaluation's time in the kernel). Keep such blocks in the heap for reuse.
const bool kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  return true;
}();

// Beyond this the film solution is not physical (the gap has closed): 10 kbar.
constexpr double kMaxFilmPressure_Pa = 1e9;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Kirchhoff transform Psi(p) = int_0^p rho/mu dp at one temperature: a table
// with exact end slopes, cubic Hermite between nodes, linear beyond.
class PsiTable {
 public:
  void build(const Fluid& f, double T, double p_hi, int n = 2048) {
    p0_ = 0;
    dp_ = (p_hi - p0_) / n;
    psi_.resize(n + 1);
    s_.resize(n + 1);
    auto slope = [&](double p) { return f.density_kg_per_m3(p, T) / f.viscosity_pa_s(p, T); };
    s_[0] = slope(p0_);
    psi_[0] = 0;
    for (int k = 0; k < n; ++k) {
      const double a = p0_ + k * dp_;
      s_[k + 1] = slope(a + dp_);
      psi_[k + 1] = psi_[k] + dp_ / 6 * (s_[k] + 4 * slope(a + 0.5 * dp_) + s_[k + 1]);  // Simpson
    }
    build_inverse();
  }
  double p_hi() const { return p0_ + dp_ * (psi_.size() - 1); }
  // dPsi/dp = rho/mu at p, interpolated from the nodes.
  // A NaN argument (a diverged iterate) gives NaN, never an index out of the table.
  double slope_at(double p) const {
    if (std::isnan(p)) return p;
    const int n = static_cast<int>(psi_.size()) - 1;
    const double x = std::clamp((p - p0_) / dp_, 0.0, static_cast<double>(n));
    const int k = std::min(n - 1, static_cast<int>(x));
    const double w = x - k;
    return (1 - w) * s_[k] + w * s_[k + 1];
  }
  double psi(double p) const {
    if (std::isnan(p)) return p;
    const int n = static_cast<int>(psi_.size()) - 1;
    if (p <= p0_) return psi_[0] + s_[0] * (p - p0_);
    if (p >= p_hi()) return psi_[n] + s_[n] * (p - p_hi());
    const int k = std::min(n - 1, static_cast<int>((p - p0_) / dp_));
    return hermite(k, (p - p0_ - k * dp_) / dp_);
  }
  // Inverse, by cubic Hermite on a uniform grid in Psi (built with the table).
  double p(double v) const {
    if (std::isnan(v)) return v;
    const int n = static_cast<int>(ip_.size()) - 1;
    if (v <= psi_.front()) return p0_ + (v - psi_.front()) / s_.front();
    if (v >= psi_.back()) return p_hi() + (v - psi_.back()) / s_.back();
    double t = (v - psi_.front()) / dq_;
    int k = std::min(n - 1, static_cast<int>(t));
    t -= k;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * ip_[k] + (t3 - 2 * t2 + t) * dq_ * is_[k] + (-2 * t3 + 3 * t2) * ip_[k + 1] +
           (t3 - t2) * dq_ * is_[k + 1];
  }
  // Exact inverse of the forward Hermite table (binary search + Newton).
  double p_exact(double v) const {
    if (std::isnan(v)) return v;
    const int n = static_cast<int>(psi_.size()) - 1;
    if (v <= psi_[0]) return p0_ + (v - psi_[0]) / s_[0];
    if (v >= psi_[n]) return p_hi() + (v - psi_[n]) / s_[n];
    const int k = static_cast<int>(std::upper_bound(psi_.begin(), psi_.end(), v) - psi_.begin()) - 1;
    double t = (v - psi_[k]) / (psi_[k + 1] - psi_[k]);
    for (int it = 0; it < 6; ++it) {  // Newton on the Hermite cubic
      const double f = hermite(k, t) - v;
      const double df = hermite_dt(k, t);
      t = std::clamp(t - f / df, 0.0, 1.0);
    }
    return p0_ + (k + t) * dp_;
  }
  void build_inverse() {
    const int n = static_cast<int>(psi_.size()) - 1;
    dq_ = (psi_.back() - psi_.front()) / n;
    ip_.resize(n + 1);
    is_.resize(n + 1);
    for (int j = 0; j <= n; ++j) {
      const double v = psi_.front() + j * dq_;
      ip_[j] = j == 0 ? p0_ : (j == n ? p_hi() : p_exact(v));
      // dp/dPsi = 1 / (dPsi/dp), the forward slope interpolated at p
      const double x = (ip_[j] - p0_) / dp_;
      const int k = std::clamp(static_cast<int>(x), 0, n - 1);
      const double w = x - k;
      is_[j] = 1.0 / ((1 - w) * s_[k] + w * s_[k + 1]);
    }
  }

 private:
  double hermite(int k, double t) const {
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * psi_[k] + (t3 - 2 * t2 + t) * dp_ * s_[k] + (-2 * t3 + 3 * t2) * psi_[k + 1] +
           (t3 - t2) * dp_ * s_[k + 1];
  }
  double hermite_dt(int k, double t) const {
    const double t2 = t * t;
    return (6 * t2 - 6 * t) * psi_[k] + (3 * t2 - 4 * t + 1) * dp_ * s_[k] + (-6 * t2 + 6 * t) * psi_[k + 1] +
           (3 * t2 - 2 * t) * dp_ * s_[k + 1];
  }
  double p0_ = 0, dp_ = 1, dq_ = 1;
  std::vector<double> psi_, s_, ip_, is_;
};

// Tables are the same for every solve with the same fluid, temperature and
// range (the march solves thousands): a small per-thread cache.
PsiTable cached_table(const Fluid& f, double T, double p_hi) {
  struct Entry { FluidKind kind; double T, p_hi, rho, mu, beta, p0; PsiTable table; };
  thread_local std::vector<Entry> cache;
  for (const Entry& e : cache)
    if (e.kind == f.kind && e.T == T && e.p_hi == p_hi && e.rho == f.constant_density_kg_per_m3 &&
        e.mu == f.constant_viscosity_pa_s && e.beta == f.constant_bulk_modulus_pa &&
        e.p0 == f.constant_reference_pressure_pa)
      return e.table;
  PsiTable t;
  t.build(f, T, p_hi);
  if (cache.size() >= 16) cache.erase(cache.begin());
  cache.push_back({f.kind, T, p_hi, f.constant_density_kg_per_m3, f.constant_viscosity_pa_s, f.constant_bulk_modulus_pa,
                   f.constant_reference_pressure_pa, t});
  return t;
}

using SpMat = Eigen::SparseMatrix<double>;

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual bool factor(const SpMat& A, std::string* err) = 0;
  virtual bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int* iters, std::string* err) = 0;
};

class CholmodSolver final : public LinearSolver {
 public:
  // With `analysed`, the pattern of A is the one analysed before: only the
  // numeric factorisation is redone (the fill-reducing ordering is reused).
  bool factor(const SpMat& A, std::string* err) override {
    if (analysed_) s_.factorize(A);
    else { s_.compute(A); analysed_ = true; }
    if (s_.info() != Eigen::Success) { *err = "CHOLMOD factorization failed (matrix not positive definite?)"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int*, std::string* err) override {
    x = s_.solve(b);
    if (s_.info() != Eigen::Success) { *err = "CHOLMOD solve failed"; return false; }
    return true;
  }
 private:
  Eigen::CholmodDecomposition<SpMat, Eigen::Lower> s_;
  bool analysed_ = false;
};

class UmfpackSolver final : public LinearSolver {
 public:
  bool factor(const SpMat& A, std::string* err) override {
    s_.compute(A);
    if (s_.info() != Eigen::Success) { *err = "UMFPACK factorization failed (singular matrix?)"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int*, std::string* err) override {
    x = s_.solve(b);
    if (s_.info() != Eigen::Success) { *err = "UMFPACK solve failed"; return false; }
    return true;
  }
 private:
  Eigen::UmfPackLU<SpMat> s_;
};

class CgSolver final : public LinearSolver {
 public:
  CgSolver(double tol, int maxit) { s_.setTolerance(tol); s_.setMaxIterations(maxit); }
  bool factor(const SpMat& A, std::string* err) override {
    s_.compute(A);
    if (s_.info() != Eigen::Success) { *err = "incomplete Cholesky preconditioner failed"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int* iters, std::string* err) override {
    if (x.size() == b.size()) x = s_.solveWithGuess(b, x).eval();
    else x = s_.solve(b);
    *iters += static_cast<int>(s_.iterations());
    if (s_.info() != Eigen::Success) {
      *err = "conjugate gradients did not converge in " + std::to_string(s_.iterations()) +
             " iterations (error " + std::to_string(s_.error()) + ")";
      return false;
    }
    return true;
  }
 private:
  Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> s_;
};

// A per-thread cache of up to 64 objects keyed by a matrix-pattern hash,
// least recently used first out; `analysed` objects keep their ordering and
// symbolic analysis.
// FNV-1a over 64-bit words (the per-thread caches' keys).
struct Fnv1a {
  std::uint64_t value = 1469598103934665603ull;
  void mix(std::uint64_t v) { value = (value ^ v) * 1099511628211ull; }
  void mix(double v) { mix(std::bit_cast<std::uint64_t>(v)); }
};

template <class Stored, class Made = Stored>
std::shared_ptr<Stored> per_thread_cached(std::uint64_t key) {
  struct Entry { std::uint64_t key; std::shared_ptr<Stored> object; };
  thread_local std::vector<Entry> cache;
  for (std::size_t k = 0; k < cache.size(); ++k)
    if (cache[k].key == key) {
      auto s = cache[k].object;
      if (k + 1 != cache.size()) { std::rotate(cache.begin() + k, cache.begin() + k + 1, cache.end()); }
      return s;
    }
  std::shared_ptr<Stored> s = std::make_shared<Made>();
  if (cache.size() >= 64) cache.erase(cache.begin());  // least recently used
  cache.push_back({key, s});
  return s;
}

// The march solves the same few patterns (one per step of the period and
// gear) thousands of times: CHOLMOD solvers are cached per thread by a hash of
// the matrix pattern, so the ordering and symbolic analysis are done once.
std::shared_ptr<LinearSolver> cached_cholmod(std::uint64_t pattern_key) {
  return per_thread_cached<LinearSolver, CholmodSolver>(pattern_key);
}

// CHOLMOD in its automatic mode (simplicial LDL' on small problems,
// supernodal LL' on large ones), with access to the factor: a simplicial
// LDL' factor's rows can be deleted and added back in place (CHOLMOD's
// Modify module: cholmod_rowdel / cholmod_rowadd).
class ModifiableCholmod : public Eigen::CholmodDecomposition<SpMat, Eigen::Lower> {
 public:
  cholmod_factor* factor() { return m_cholmodFactor; }
  bool modifiable() const { return m_cholmodFactor && !m_cholmodFactor->is_super && !m_cholmodFactor->is_ll; }
};
// The JFO full-film block has the pattern of the Poiseuille matrix: its
// factorisation is cached by the same pattern hash, in a separate object (the
// Poiseuille factorisation itself is still needed afterwards for the linear
// responses).
struct JfoCholmod {
  ModifiableCholmod chol;
  bool analysed = false;  // the pattern's ordering and symbolic analysis are done
};

// The JFO Jacobian J (full) and its full-film block L (lower triangle) have
// the Poiseuille matrix's pattern (each unknown and its face neighbours):
// built directly in compressed form, with where each interior face's
// off-diagonal entries and each unknown's diagonal sit in the value arrays,
// so that J and L are assembled in place (values only).
struct JfoPattern {
  SpMat J, L;
  std::vector<std::array<int, 2>> j_face;  // J's (a,b) and (b,a) of face a-b
  std::vector<int> j_diag, l_face, l_diag;
  // each unknown u's neighbours with the faces joining them (neighbour, face),
  // ascending: adj[start[u]] .. adj[start[u + 1] - 1]; a neighbour joined by
  // two faces (a period of two cells) comes twice in a row
  std::vector<int> start;
  std::vector<std::pair<int, int>> adj;
  JfoPattern(const std::vector<std::pair<int, int>>& faces, int nu) : start(nu + 1, 0) {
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
};

// A column-major matrix from triplets already in its storage order (columns
// ascending, rows ascending within each, no duplicates: as read off another
// column-major matrix), built in place without setFromTriplets' sort.
void set_from_ordered_triplets(SpMat& M, Eigen::Index rows, Eigen::Index cols,
                               const std::vector<Eigen::Triplet<double>>& t) {
  M.resize(rows, cols);
  M.resizeNonZeros(static_cast<Eigen::Index>(t.size()));
  int *outer = M.outerIndexPtr(), *inner = M.innerIndexPtr();
  double* value = M.valuePtr();
  std::size_t k = 0;
  bool ordered = true;
  for (Eigen::Index c = 0; c < cols; ++c) {
    outer[c] = static_cast<int>(k);
    for (; k < t.size() && t[k].col() == c; ++k) {
      inner[k] = t[k].row();
      value[k] = t[k].value();
      ordered = ordered && (k == static_cast<std::size_t>(outer[c]) || inner[k] > inner[k - 1]);
    }
  }
  outer[cols] = static_cast<int>(k);
  ordered = ordered && k == t.size();
  if (!ordered) throw std::logic_error("set_from_ordered_triplets: triplets out of storage order");
}

// The forward substitution L z = s on a simplicial LDL' factor (unit L, by
// columns; the diagonal entry first) for a sparse s of `w` columns (z: n x w,
// row-major, holding s): only the rows s reaches, from row j0 (the first of
// s). touched marks the rows written (s's on entry) and touched_list lists
// them; the caller clears both. Width: w at compile time, or 0 for w.
template <int Width>
void forward_from_reach(const cholmod_factor* F, int j0, int w_runtime, double* z, std::vector<char>& touched,
                        std::vector<int>& touched_list) {
  const int* Lp = static_cast<const int*>(F->p);
  const int* Li = static_cast<const int*>(F->i);
  const int* Lnz = static_cast<const int*>(F->nz);
  const double* Lx = static_cast<const double*>(F->x);
  const int w = Width > 0 ? Width : w_runtime;
  const int n = static_cast<int>(F->n);
  for (int j = j0; j < n; ++j) {
    if (!touched[j]) continue;
    const double* zj = z + static_cast<std::size_t>(j) * w;
    for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) {
      double* zi = z + static_cast<std::size_t>(Li[q]) * w;
      const double l = Lx[q];
      for (int k = 0; k < w; ++k) zi[k] -= l * zj[k];
      if (!touched[Li[q]]) { touched[Li[q]] = 1; touched_list.push_back(Li[q]); }
    }
  }
}

std::unique_ptr<LinearSolver> make_solver(const FilmOptions& o) {
  switch (o.linear_solver) {
    case LinearSolverKind::Cholmod: return std::make_unique<CholmodSolver>();
    case LinearSolverKind::Umfpack: return std::make_unique<UmfpackSolver>();
    case LinearSolverKind::ConjugateGradient: return std::make_unique<CgSolver>(o.cg_relative_tolerance, o.cg_max_iterations);
  }
  return nullptr;
}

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
  std::shared_ptr<const struct TemperatureFactors> temperature;
};

struct TemperatureFactors {
  std::vector<double> conductance, viscosity_part;
};

Discretization discretize(const FilmProblem& pr, const FilmOptions& o, std::string* err) {
  const StructuredGrid& G = *pr.grid;
  Discretization D;
  const int n = G.cells();
  D.unknown.assign(n, -1);
  D.cell_of.reserve(n);
  D.inner.reserve(2 * static_cast<std::size_t>(n));  // (at most two faces per cell from the lower-index side)
  for (int c = 0; c < n; ++c)
    if (pr.cell_patch[c] == kFilmCell) {
      D.unknown[c] = static_cast<int>(D.cell_of.size());
      D.cell_of.push_back(c);
    }
  const double sigma = o.flow_factors ? std::hypot(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double ratio = o.flow_factors ? flow::roughness_ratio(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double floor = std::max(o.h_floor_m, o.h_floor_sigma_fraction * sigma);
  D.coef.resize(n);
  // Below H = 0.5 the Patir-Cheng fits are not valid (docs/model.md §4). Our
  // continuation: the pressure-flow coefficient phi_x h^3/12 is held at its
  // H = 0.5 value (the factor alone held would let h^3 close the film while
  // the Couette transport h_T stays finite, and the film would need unbounded
  // pressures to pass it); contact carries the load there.
  const double h_flow_min = 0.5 * sigma;
  // The coefficients at h and, with slopes, their derivatives (analytic:
  // d h_T / dh = phi_c; 0 where held, below H = 0.5 or at the h floor).
  auto coef_at = [&](double h, bool slopes) {
    CellCoef k{};
    const double hf = std::max(h, h_flow_min);
    const flow::FilmFactors ff = flow::film_factors(h, sigma, slopes);
    const double px = ff.phi_x;
    k.k = px * hf * hf * hf / 12.0;
    k.ht = ff.hT + (sigma > 0 ? sigma * ratio * ff.Phi_s : 0.0);
    k.phic = ff.phi_c;
    if (slopes) {
      const double dpx = sigma > 0 ? ff.phi_x_slope / sigma : 0.0;
      k.dk = dpx * hf * hf * hf / 12.0 + (h > h_flow_min ? px * hf * hf / 4.0 : 0.0);
      k.dht = k.phic + (sigma > 0 ? ratio * ff.Phi_s_slope : 0.0);
      k.dphic = ff.phi_c_slope;
    }
    return k;
  };
  // Temperature factor of the Poiseuille conductance (see FilmProblem::temperature_k_cell).
  const bool per_cell_T = !pr.temperature_k_cell.empty();
  const double T_ref = pr.temperature_k;
  const double s_ref = per_cell_T ? pr.fluid.density_kg_per_m3(kAtmosphere_Pa, T_ref) / pr.fluid.viscosity_pa_s(kAtmosphere_Pa, T_ref) : 1.0;
  // The factors depend on the fluid, the temperature field and the film cells
  // alone, which the march holds for a period of many solves: kept per thread
  // by a hash of the three.
  std::shared_ptr<TemperatureFactors> tfs;
  const std::vector<double>* tf = nullptr;
  if (per_cell_T) {
    const Fluid& f = pr.fluid;
    Fnv1a key;
    key.mix(static_cast<std::uint64_t>(f.kind));
    for (double v : {T_ref, f.constant_density_kg_per_m3, f.constant_viscosity_pa_s, f.constant_bulk_modulus_pa,
                     f.constant_reference_pressure_pa})
      key.mix(v);
    for (double v : pr.temperature_k_cell) key.mix(v);
    for (int c : D.cell_of) key.mix(static_cast<std::uint64_t>(c));
    tfs = per_thread_cached<TemperatureFactors>(key.value);
    const std::size_t nu = D.cell_of.size();
    if (tfs->conductance.size() != nu) {
      // (filled aside and moved in at the end: a law that throws part way,
      // e.g. water below its Vogel temperature, leaves the entry empty)
      std::vector<double> conductance(nu, 1.0), viscosity_part(nu);
      for (std::size_t u = 0; u < nu; ++u) {
        const double Tc = pr.temperature_k_cell[D.cell_of[u]];
        const double part = f.viscosity_temperature_part(Tc), rho = f.density_kg_per_m3(kAtmosphere_Pa, Tc);
        viscosity_part[u] = part;
        // (= density / viscosity_pa_s at one atmosphere, bit for bit)
        if (Tc != T_ref) conductance[u] = rho / f.viscosity_from_parts(kAtmosphere_Pa, rho, part) / s_ref;
      }
      tfs->viscosity_part = std::move(viscosity_part);
      tfs->conductance = std::move(conductance);
    }
    tf = &tfs->conductance;
    D.temperature = tfs;
  }
  for (std::size_t u = 0; u < D.cell_of.size(); ++u) {
    const int c = D.cell_of[u];
    const double h = std::max(pr.h_m[c], floor);
    CellCoef& k = D.coef[c];
    k = coef_at(h, pr.h_m[c] > floor);  // (the derivatives for the gap sensitivities)
    if (tf) {
      k.k *= (*tf)[u];
      k.dk *= (*tf)[u];
    }
  }
  auto u_xi = [&](int c) { return pr.u_xi_m_per_s.empty() ? 0.0 : pr.u_xi_m_per_s[c]; };
  auto u_eta = [&](int c) { return pr.u_eta_m_per_s.empty() ? 0.0 : pr.u_eta_m_per_s[c]; };
  const int nx = G.n_xi(), ny = G.n_eta;
  D.squeeze.assign(D.cell_of.size(), 0.0);
  D.area.resize(D.cell_of.size());
  for (std::size_t u = 0; u < D.cell_of.size(); ++u) {
    const int c = D.cell_of[u];
    const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
    D.area[u] = pr.film_area(c);
    D.squeeze[u] = D.coef[c].phic * dh * D.area[u];
  }
  // Face between film cell P and a neighbour across a face of length L, with
  // centre-to-face distances dP, dN, normal velocity (out of P) un.
  auto add_face = [&](int P, int side, int N_cell, int edge_label, double L, double dP, double dN, double un_P,
                      double un_N, double p_override) {
    if (N_cell >= 0 && pr.cell_patch[N_cell] == kFilmCell) {
      if (D.unknown[N_cell] < 0) return;
      const CellCoef &a = D.coef[P], &b = D.coef[N_cell];
      const double a_face = L / (dP / a.k + dN / b.k);
      const double w = dP / (dP + dN);
      const double ht = (dP * a.ht / a.k + dN * b.ht / b.k) / (dP / a.k + dN / b.k);  // flux-consistent with a_face (exact at a step)
      const double un = (1 - w) * un_P + w * un_N;
      // each interior face once: from the lower-index cell
      if (P < N_cell) D.inner.push_back({P, N_cell, a_face, 0.5 * un * ht * L, L, dP, dN, un, side, side ^ 1});
      return;
    }
    const int label = N_cell >= 0 ? pr.cell_patch[N_cell] : edge_label;
    if (label == kWallCell) return;
    const double pf = std::isnan(p_override) ? pr.patch_pressure_pa[label] : p_override;
    if (N_cell >= 0 && !pr.boundary_fraction.empty()) {  // cut cell: boundary where it really is
      const double f = pr.boundary_fraction[4 * static_cast<std::size_t>(P) + side];
      if (!std::isnan(f)) dP = f * (dP + dN);
    }
    D.bnd.push_back({P, label, pf, L * D.coef[P].k / dP, 0.5 * un_P * D.coef[P].ht * L, L, dP, un_P, side});
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int c : D.cell_of) {
    const int i = c % nx, j = c / nx;
    const double dxi = G.d_xi(i);
    // xi- and xi+ faces
    if (i > 0) add_face(c, 0, c - 1, 0, G.xi_face_length(i), 0.5 * dxi, 0.5 * G.d_xi(i - 1), -u_xi(c), -u_xi(c - 1), nan);
    else add_face(c, 0, -1, pr.edge_xi_lo[j], G.xi_face_length(0), 0.5 * dxi, 0, -u_xi(c), 0, nan);
    if (i < nx - 1) add_face(c, 1, c + 1, 0, G.xi_face_length(i + 1), 0.5 * dxi, 0.5 * G.d_xi(i + 1), u_xi(c), u_xi(c + 1), nan);
    else add_face(c, 1, -1, pr.edge_xi_hi[j], G.xi_face_length(nx), 0.5 * dxi, 0, u_xi(c), 0,
                  pr.edge_xi_hi_pressure_pa.empty() ? nan : pr.edge_xi_hi_pressure_pa[j]);
    // eta- and eta+ faces
    const double L = G.eta_face_length(i), h = 0.5 * G.eta_spacing(i);
    if (const int N = G.neighbour(c, 2); N >= 0) add_face(c, 2, N, 0, L, h, h, -u_eta(c), -u_eta(N), nan);
    else add_face(c, 2, -1, pr.edge_eta_lo[i], L, h, 0, -u_eta(c), 0, nan);
    if (const int N = G.neighbour(c, 3); N >= 0) add_face(c, 3, N, 0, L, h, h, u_eta(c), u_eta(N), nan);
    else add_face(c, 3, -1, pr.edge_eta_hi[i], L, h, 0, u_eta(c), 0, nan);
  }
  if (ny == 1 && G.periodic_eta) { *err = "a periodic direction needs at least 2 cells"; }
  return D;
}


// FNV-1a hash of the Poiseuille matrix's pattern (the solver caches' key).
std::uint64_t pattern_key(const Discretization& D) {
  Fnv1a key;
  key.mix(static_cast<std::uint64_t>(D.cell_of.size()));
  for (const InteriorFace& f : D.inner)
    key.mix((static_cast<std::uint64_t>(D.unknown[f.P]) << 32) | static_cast<std::uint64_t>(D.unknown[f.N]));
  return key.value;
}

// JFO / Elrod-Adams complementarity by a semismooth Newton method on one
// unknown phi per film cell (after Giacopini et al. 2010 / Woloszynski et al.
// 2015): Psi = Psi_cav + max(phi, 0), theta = 1 + min(phi, 0) / c_theta. The
// residual is the cell mass balance with the Couette flux carrying theta from
// the upstream cell (Ausas et al. 2007); it is piecewise linear in phi, so
// Newton converges in one step once the cavity boundary is found. Density is
// lagged (updated after each step). Returns false with a message if not converged.
struct JfoResult { bool converged = false; int iterations = 0, row_updates = 0; std::string message; };

// B -> X with X = J^-1 B (the columns of B solved together) for a kept
// Jacobian J; false on failure (err says why)
using LinearSolve = std::function<bool(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* err)>;

// with_jacobian (may be null): called once on convergence, after x and theta
// hold the solution, with the solve of the final Newton system's Jacobian
// (the cavity set of the solution, the final density): the linearisation of
// the complementarity problem at fixed cavity set, for the linear responses.
JfoResult solve_jfo(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmOptions& o,
                    std::vector<double>& rho, Eigen::VectorXd& x, std::vector<double>& theta,
                    const std::function<void(const LinearSolve&)>* with_jacobian) {
  JfoResult res;
  const int nu = static_cast<int>(D.cell_of.size());
  const double T = pr.temperature_k;
  const double pcav = pr.fluid.cavitation_pressure_pa;
  const double psi_cav = table.psi(pcav);
  const double c_theta = pr.fluid.density_kg_per_m3(pcav, T) / pr.fluid.viscosity_pa_s(pcav, T) * 1e5;
  std::vector<double> psi_d(D.bnd.size());
  for (std::size_t k = 0; k < D.bnd.size(); ++k) psi_d[k] = table.psi(D.bnd[k].p_face);
  Eigen::VectorXd phi(nu);
  // Start from the full-film solution: where it falls below p_cav, a cavity
  // (theta from the shortfall, held in [0.5, 1)), elsewhere the full film.
  for (int u = 0; u < nu; ++u) phi[u] = std::max(x[u] - psi_cav, -0.5 * c_theta);
  if (pr.initial_theta.size() == pr.cell_patch.size())  // warm start: the previous cavity
    for (int u = 0; u < nu; ++u) {
      const double tg = pr.initial_theta[D.cell_of[u]];
      if (tg < 1 - 1e-12) phi[u] = std::min(phi[u], (std::max(tg, 0.0) - 1) * c_theta);
      else phi[u] = std::max(phi[u], 0.0);
    }
  double scale = 0;  // mass-flow scale: boundary fluxes of the start (the full-film solution or the warm start)
  for (std::size_t k = 0; k < D.bnd.size(); ++k) {
    const BoundaryFace& f = D.bnd[k];
    scale += std::abs(f.a * (x[D.unknown[f.P]] - psi_d[k]) + rho[f.P] * f.couette);
  }
  scale = std::max(scale, 1e-300);

  // J and the full-film block L, assembled in place on their pattern
  JfoPattern pat = [&] {
    std::vector<std::pair<int, int>> faces(D.inner.size());
    for (std::size_t k = 0; k < D.inner.size(); ++k) faces[k] = {D.unknown[D.inner[k].P], D.unknown[D.inner[k].N]};
    return JfoPattern(faces, nu);
  }();
  SpMat& J = pat.J;
  SpMat& L = pat.L;
  double* const jv = J.valuePtr();
  const std::array<int, 2>* const j_face = pat.j_face.data();
  const int* const j_diag = pat.j_diag.data();
  auto eval = [&](const Eigen::VectorXd& ph, Eigen::VectorXd& R, bool jac) {
    R.setZero(nu);
    if (jac) std::fill(jv, jv + J.nonZeros(), 0.0);
    auto psi = [&](int u) { return psi_cav + std::max(ph[u], 0.0); };
    auto th = [&](int u) { return 1.0 + std::min(ph[u], 0.0) / c_theta; };
    auto dpsi = [&](int u) { return ph[u] >= 0 ? 1.0 : 0.0; };
    auto dth = [&](int u) { return ph[u] >= 0 ? 0.0 : 1.0 / c_theta; };
    for (std::size_t k = 0; k < D.inner.size(); ++k) {
      const InteriorFace& f = D.inner[k];
      const int a = D.unknown[f.P], b = D.unknown[f.N];
      const double rc = 0.5 * (rho[f.P] + rho[f.N]) * f.couette;
      const bool out = f.couette >= 0;  // from P to N: P is upstream
      const double m = f.a * (psi(a) - psi(b)) + rc * (out ? th(a) : th(b));
      R[a] += m;
      R[b] -= m;
      if (jac) {
        const double ja = f.a * dpsi(a) + (out ? rc * dth(a) : 0.0);
        const double jb = -f.a * dpsi(b) + (out ? 0.0 : rc * dth(b));
        jv[j_diag[a]] += ja; jv[j_face[k][0]] += jb;
        jv[j_face[k][1]] -= ja; jv[j_diag[b]] -= jb;
      }
    }
    for (std::size_t k = 0; k < D.bnd.size(); ++k) {
      const BoundaryFace& f = D.bnd[k];
      const int a = D.unknown[f.P];
      const double rc = rho[f.P] * f.couette;
      const bool out = f.couette >= 0;  // inflow from a patch is liquid (theta = 1)
      R[a] += f.a * (psi(a) - psi_d[k]) + rc * (out ? th(a) : 1.0);
      if (jac) jv[j_diag[a]] += f.a * dpsi(a) + (out ? rc * dth(a) : 0.0);
    }
    for (int u = 0; u < nu; ++u) {
      const double rs = rho[D.cell_of[u]] * D.squeeze[u];
      R[u] += rs * th(u);
      if (jac) jv[j_diag[u]] += rs * dth(u);
    }
  };

  // Each Newton system is solved by a Schur complement on the cavity cells:
  // the full-film block J_FF is the (SPD) Poiseuille matrix restricted to the
  // full-film cells, factorised by CHOLMOD on a fixed pattern (cavity rows
  // become identity rows); the cavity block is small and solved by sparse LU.
  // J_FC has columns only at cavity cells upstream of the film (reformation).
  // J_FF depends on the cavity set only (the matrix depends on h alone): while
  // the set holds, its factorisation and the Schur complement of the last
  // change are kept (a chord step; only the lagged density moves them).
  std::vector<double> diag_a(nu, 0.0);
  for (const InteriorFace& f : D.inner) { diag_a[D.unknown[f.P]] += f.a; diag_a[D.unknown[f.N]] += f.a; }
  for (const BoundaryFace& f : D.bnd) diag_a[D.unknown[f.P]] += f.a;
  const std::shared_ptr<JfoCholmod> cached = per_thread_cached<JfoCholmod>(pattern_key(D));
  auto& chol = cached->chol;
  constexpr int kMaxSchurColumns = 400;
  Eigen::UmfPackLU<SpMat> lu;
  lu.umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
  bool lu_analysed = false;
  Eigen::VectorXd R(nu), Rn(nu), step(nu), trial(nu);
  std::vector<int> cidx(nu), prev_cidx;
  // the kept factorisations of the last cavity set
  enum class Kept { None, Full, Lu, Schur } kept = Kept::None;
  int nc = 0;
  std::vector<int> cav_cells, K;
  SpMat JCF, JFC;                // J_CF, and J_FC's columns K
  std::vector<char> need;        // Schur products: rows of the factor needed
  std::vector<int> need_list;
  Eigen::VectorXd work;
  std::vector<char> touched;     // rows of work the forward substitution has reached
  std::vector<int> touched_list; // (those rows)
  constexpr int kCwBlock = 16;  // (the cw_block widths below assume 16)
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> slu;
  using RowMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  SpMat JCC;                     // J_CC, by columns and by rows
  RowMat JCC_rows;
  std::vector<int> cc_order;     // an upwind order of the cavity cells
  bool cc_upwind = false;        // J_CC is triangular in cc_order: the Woodbury solve
  Eigen::MatrixXd wood_G;
  Eigen::FullPivLU<Eigen::MatrixXd> wood_lu;
  auto cc_solve = [&](auto& b) {  // b = J_CC^-1 b, by substitution in cc_order
    for (int r : cc_order) {
      double d = 1;
      for (RowMat::InnerIterator itc(JCC_rows, r); itc; ++itc) {
        if (itc.col() == r) { d = itc.value(); continue; }
        for (int j = 0; j < b.cols(); ++j) b(r, j) -= itc.value() * b(itc.col(), j);
      }
      for (int j = 0; j < b.cols(); ++j) b(r, j) /= d;
    }
  };
  // for the row updates: the factor's inverse permutation, one n-by-1 column
  std::vector<int> pinv;
  cholmod_common& chol_common = chol.cholmod();
  auto free_sparse = [&chol_common](cholmod_sparse* m) { cholmod_free_sparse(&m, &chol_common); };
  std::unique_ptr<cholmod_sparse, decltype(free_sparse)> rcol(nullptr, free_sparse);
  // (the ordering is the pattern's, the same for every factorisation)
  auto ensure_pinv = [&](const cholmod_factor* F) {
    if (!pinv.empty()) return;
    pinv.resize(nu);
    const int* perm = static_cast<const int*>(F->Perm);
    for (int k = 0; k < nu; ++k) pinv[perm[k]] = k;
  };
  // The cavity part of a Schur step: d_C = S^-1 rc, S = J_CC - J_CF J_FF^-1
  // J_FC (by the Woodbury formula where J_CC is upwind-triangular, else by
  // the sparse LU of S); rc is overwritten.
  auto schur_cavity_solve = [&](auto& rc) {
    using Mat = std::decay_t<decltype(rc)>;
    if (!cc_upwind) return Mat(slu.solve(rc));
    cc_solve(rc);
    Mat dC = rc;
    if (!K.empty()) {
      Mat ez(static_cast<Eigen::Index>(K.size()), rc.cols());
      for (std::size_t k = 0; k < K.size(); ++k) ez.row(static_cast<Eigen::Index>(k)) = rc.row(cidx[K[k]]);
      dC += wood_G * wood_lu.solve(ez);
    }
    return dC;
  };
  // The Schur solve below on the simplicial LDL' factor itself (P J_FF P' =
  // L D L'), with one full solve instead of two: z = D^-1 L^-1 P r_F once;
  // J_CF y needs y only at the film cells next to the cavity, which a partial
  // backward substitution (the needed rows of the Schur products) gives; and
  // the full-film part J_FF^-1 (r_F - J_FC d_K) is the backward substitution
  // of z less D^-1 L^-1 P J_FC d_K, a forward substitution from J_FC's few
  // rows (their reach only). Width: the columns (1 or 6), or 0 for b.cols().
  std::vector<double> ldl_z, ldl_v, ldl_s;  // nu x m, row-major (ldl_s kept zero between uses)
  auto schur_solve_ldl = [&]<int Width, class B, class Out>(const B& b, Out& out) {
    const int m = Width > 0 ? Width : static_cast<int>(b.cols());
    cholmod_factor* F = chol.factor();
    const int* Lp = static_cast<const int*>(F->p);
    const int* Li = static_cast<const int*>(F->i);
    const int* Lnz = static_cast<const int*>(F->nz);
    const double* Lx = static_cast<const double*>(F->x);
    const std::size_t len = static_cast<std::size_t>(nu) * m;
    ldl_z.assign(len, 0.0);
    if (ldl_v.size() < len) ldl_v.resize(len);
    if (ldl_s.size() < len) ldl_s.assign(len, 0.0);
    double* z = ldl_z.data();
    for (int u = 0; u < nu; ++u)
      if (cidx[u] < 0)
        for (int k = 0; k < m; ++k) z[static_cast<std::size_t>(pinv[u]) * m + k] = b(u, k);
    for (int j = 0; j < nu; ++j) {  // L z = P r_F
      const double* zj = z + static_cast<std::size_t>(j) * m;
      for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) {
        double* zi = z + static_cast<std::size_t>(Li[q]) * m;
        const double l = Lx[q];
        for (int k = 0; k < m; ++k) zi[k] -= l * zj[k];
      }
    }
    for (int j = 0; j < nu; ++j) {
      const double d = Lx[Lp[j]];
      for (int k = 0; k < m; ++k) z[static_cast<std::size_t>(j) * m + k] /= d;
    }
    // y = J_FF^-1 r_F on the needed rows: L' v = z there
    double* v = ldl_v.data();
    for (auto jt = need_list.rbegin(); jt != need_list.rend(); ++jt) {
      const int j = *jt;
      double* vj = v + static_cast<std::size_t>(j) * m;
      const double* zj = z + static_cast<std::size_t>(j) * m;
      for (int k = 0; k < m; ++k) vj[k] = zj[k];
      for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) {
        const double* vi = v + static_cast<std::size_t>(Li[q]) * m;
        const double l = Lx[q];
        for (int k = 0; k < m; ++k) vj[k] -= l * vi[k];
      }
    }
    // r_C - J_CF y
    Eigen::MatrixXd rc(nc, m);
    for (int k = 0; k < nc; ++k)
      for (int c = 0; c < m; ++c) rc(k, c) = b(cav_cells[k], c);
    for (int col = 0; col < JCF.outerSize(); ++col)
      for (SpMat::InnerIterator itc(JCF, col); itc; ++itc) {
        const double* vr = v + static_cast<std::size_t>(pinv[col]) * m;
        for (int c = 0; c < m; ++c) rc(itc.row(), c) -= itc.value() * vr[c];
      }
    const Eigen::MatrixXd dC = schur_cavity_solve(rc);
    // z -= D^-1 L^-1 P J_FC d_K, from J_FC's rows through their reach
    double* sv = ldl_s.data();
    if (touched.size() != static_cast<std::size_t>(nu)) touched.assign(nu, 0);
    int j0 = nu;
    touched_list.clear();
    for (std::size_t k = 0; k < K.size(); ++k)
      for (SpMat::InnerIterator itb(JFC, static_cast<Eigen::Index>(k)); itb; ++itb) {
        const int j = pinv[itb.row()];
        const int r = cidx[K[k]];
        for (int c = 0; c < m; ++c) sv[static_cast<std::size_t>(j) * m + c] += itb.value() * dC(r, c);
        if (!touched[j]) { touched[j] = 1; touched_list.push_back(j); }
        j0 = std::min(j0, j);
      }
    forward_from_reach<Width>(F, j0, m, sv, touched, touched_list);
    for (int j : touched_list) {
      const double d = Lx[Lp[j]];
      double* sj = sv + static_cast<std::size_t>(j) * m;
      double* zj = z + static_cast<std::size_t>(j) * m;
      for (int k = 0; k < m; ++k) { zj[k] -= sj[k] / d; sj[k] = 0; }
      touched[j] = 0;
    }
    for (int j = nu - 1; j >= 0; --j) {  // L' x = z, in place
      double* zj = z + static_cast<std::size_t>(j) * m;
      for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) {
        const double* zi = z + static_cast<std::size_t>(Li[q]) * m;
        const double l = Lx[q];
        for (int k = 0; k < m; ++k) zj[k] -= l * zi[k];
      }
    }
    out.resize(nu, m);
    for (int u = 0; u < nu; ++u) {
      if (cidx[u] >= 0) {
        for (int c = 0; c < m; ++c) out(u, c) = dC(cidx[u], c);
      } else {
        const double* xs = z + static_cast<std::size_t>(pinv[u]) * m;
        for (int c = 0; c < m; ++c) out(u, c) = xs[c];
      }
    }
  };
  // J out = b with the kept factorisations of the current cavity set (b a
  // vector, or a matrix of right-hand sides solved together)
  auto kept_solve = [&](const auto& b_in, auto& out) {
    using Mat = std::decay_t<decltype(out)>;
    const Mat& b = b_in;  // (an expression evaluated once)
    const Eigen::Index m = b.cols();
    if (kept == Kept::Lu) { out = lu.solve(b); return; }
    if (kept == Kept::Schur && !K.empty() && chol.modifiable()) {
      if (m == 1) schur_solve_ldl.template operator()<1>(b, out);  // a Newton step
      else if (m == 6) schur_solve_ldl.template operator()<6>(b, out);  // the responses to three squeeze and three gap modes
      else schur_solve_ldl.template operator()<0>(b, out);
      return;
    }
    Mat rF = b;
    for (int u : cav_cells) rF.row(u).setZero();
    const Mat y = chol.solve(rF);
    if (kept == Kept::Full) { out = y; return; }
    Mat rc(nc, m);
    for (int k = 0; k < nc; ++k) rc.row(k) = b.row(cav_cells[k]);
    rc -= JCF * y;
    const Mat dC = schur_cavity_solve(rc);
    if (!K.empty()) {  // the full-film part: J_FF dF = r_F - J_FC dC
      Mat dK(static_cast<Eigen::Index>(K.size()), m);
      for (std::size_t k = 0; k < K.size(); ++k) dK.row(static_cast<Eigen::Index>(k)) = dC.row(cidx[K[k]]);
      rF -= JFC * dK;
      out = chol.solve(rF);
    } else {
      out = y;
    }
    for (int k = 0; k < nc; ++k) out.row(cav_cells[k]) = dC.row(k);
  };
  int crawl = 0;              // consecutive steps that only turned cavity cells full
  std::vector<int> upwind;    // built when first needed
  for (int it = 0; it < o.max_newton_iterations; ++it) {
    res.iterations = it + 1;
    // full-film (F) and cavity (C) cells
    nc = 0;
    cav_cells.clear();
    for (int u = 0; u < nu; ++u) {
      if (phi[u] >= 0) cidx[u] = -1;
      else { cidx[u] = nc++; cav_cells.push_back(u); }
    }
    // the Jacobian's entries are needed only for a new cavity set (J_FF and
    // the Schur blocks are kept while the set holds)
    const bool new_set = kept == Kept::None || cidx != prev_cidx;
    eval(phi, R, new_set);
    const double rn = R.lpNorm<Eigen::Infinity>() / scale;
    // Converged. With a Jacobian wanted, the factorisations are first brought
    // to the solution's cavity set (below; usually that of the last step).
    const bool done = rn <= o.newton_tolerance;
    if (done && !with_jacobian) { res.converged = true; break; }
    if (new_set) {
      // A few cells changing side: delete their rows from the factorisation
      // (new cavity cells) and add them back (new full-film cells), each a
      // rank-2 update; many: factorise afresh.
      int changed = 0;
      if (kept != Kept::None)
        for (int u = 0; u < nu; ++u) changed += (cidx[u] < 0) != (prev_cidx[u] < 0);
      bool modified = false;
      if (kept != Kept::None && changed <= o.jfo_row_update_limit && chol.modifiable()) {
        cholmod_factor* F = chol.factor();
        cholmod_common& cc = chol.cholmod();
        ensure_pinv(F);
        bool ok = true;
        std::vector<char> present(nu);
        for (int u = 0; u < nu; ++u) present[u] = prev_cidx[u] < 0;
        for (int u = 0; u < nu && ok; ++u)
          if (cidx[u] >= 0 && present[u]) { ok = cholmod_rowdel(pinv[u], nullptr, F, &cc) != 0; present[u] = 0; }
        for (int u = 0; u < nu && ok; ++u) {
          if (cidx[u] >= 0 || present[u]) continue;
          if (!rcol) rcol.reset(cholmod_allocate_sparse(nu, 1, 16, 0, 1, 0, CHOLMOD_REAL, &cc));
          if (!rcol) { ok = false; break; }
          int* ri = static_cast<int*>(rcol->i);
          double* rx = static_cast<double*>(rcol->x);
          int nz = 0;
          ri[nz] = pinv[u]; rx[nz++] = diag_a[u];
          for (int q = pat.start[u]; q < pat.start[u + 1] && nz < 16; ++q) {
            const auto [v, k] = pat.adj[q];
            if (!present[v]) continue;
            // two faces to the same neighbour: one entry, their sum
            if (q > pat.start[u] && pat.adj[q - 1].first == v) { rx[nz - 1] -= D.inner[k].a; continue; }
            ri[nz] = pinv[v];
            rx[nz++] = -D.inner[k].a;
          }
          static_cast<int*>(rcol->p)[0] = 0;
          static_cast<int*>(rcol->p)[1] = nz;
          ok = cholmod_rowadd(pinv[u], rcol.get(), F, &cc) != 0;
          present[u] = 1;
        }
        if (!ok) { res.message = "CHOLMOD row update of the JFO full-film block failed"; return res; }
        modified = true;
        ++res.row_updates;
      }
      if (!modified) {
        double* lv = L.valuePtr();
        std::fill(lv, lv + L.nonZeros(), 0.0);  // (+=: two faces may join the same two cells)
        for (std::size_t k = 0; k < D.inner.size(); ++k) {
          const int a = D.unknown[D.inner[k].P], b = D.unknown[D.inner[k].N];
          if (cidx[a] < 0 && cidx[b] < 0) lv[pat.l_face[k]] -= D.inner[k].a;
        }
        for (int u = 0; u < nu; ++u) lv[pat.l_diag[u]] = cidx[u] < 0 ? diag_a[u] : 1.0;
        if (!cached->analysed) { chol.analyzePattern(L); cached->analysed = true; }
        chol.factorize(L);
        if (chol.info() != Eigen::Success) { res.message = "CHOLMOD factorization of the JFO full-film block failed"; return res; }
      }
      prev_cidx = cidx;
      // Count the cavity columns feeding full-film rows; many of them make the
      // Schur complement dearer than one sparse LU of the whole Jacobian.
      int nk = 0;
      if (nc > 0) {
        for (int col = 0; col < nu; ++col) {
          if (cidx[col] < 0) continue;
          for (SpMat::InnerIterator itj(J, col); itj; ++itj)
            if (itj.value() != 0 && cidx[itj.row()] < 0) { nk++; break; }
        }
      }
      if (nc == 0) {
        kept = Kept::Full;
      } else if (nk > kMaxSchurColumns && nk > nc / 2) {
        if (!lu_analysed) { lu.analyzePattern(J); lu_analysed = true; }
        lu.factorize(J);
        if (lu.info() != Eigen::Success) { res.message = "UMFPACK factorization of the JFO Jacobian failed"; return res; }
        kept = Kept::Lu;
      } else {
        // Blocks from J (column-major): J_FC columns K, J_CF and J_CC.
        K.clear();                   // cavity columns that feed full-film rows
        std::vector<int> kpos(nu, -1);
        std::vector<Eigen::Triplet<double>> tcf, tcc, tfc;
        for (int col = 0; col < nu; ++col)
          for (SpMat::InnerIterator itj(J, col); itj; ++itj) {
            const int row = static_cast<int>(itj.row());
            const double v = itj.value();
            if (v == 0) continue;
            const bool rc = cidx[row] >= 0, cc = cidx[col] >= 0;
            if (rc && cc) tcc.emplace_back(cidx[row], cidx[col], v);
            else if (rc && !cc) tcf.emplace_back(cidx[row], col, v);
            else if (!rc && cc) {
              if (kpos[col] < 0) { kpos[col] = static_cast<int>(K.size()); K.push_back(col); }
              tfc.emplace_back(row, kpos[col], v);
            }
          }
        // (the triplets come in J's storage order)
        set_from_ordered_triplets(JCF, nc, nu, tcf);
        set_from_ordered_triplets(JFC, nu, static_cast<Eigen::Index>(K.size()), tfc);
        // J_CC alone is the upwind Couette transport of theta through the
        // cavity: each cell's row reads its own theta and its upstream
        // neighbours', so unless the flow closes a loop inside the cavity it
        // is triangular in an upwind order of the cells (found by Kahn's
        // topological sort). Then the Schur complement S = J_CC - CW E'
        // (E: the columns K) is solved by the Woodbury formula, with
        // substitutions in that order and a dense |K| x |K| LU, instead of a
        // sparse LU of S.
        set_from_ordered_triplets(JCC, nc, nc, tcc);
        JCC_rows = JCC;
        {
          std::vector<int> pending(nc, 0);  // upstream cells not yet ordered
          bool diag = true;
          for (int r = 0; r < nc && diag; ++r) {
            bool has_diag = false;
            for (RowMat::InnerIterator itc(JCC_rows, r); itc; ++itc) {
              if (itc.col() == r) has_diag = itc.value() != 0;
              else ++pending[r];
            }
            diag = has_diag;
          }
          cc_order.clear();
          if (diag) {
            for (int r = 0; r < nc; ++r)
              if (pending[r] == 0) cc_order.push_back(r);
            for (std::size_t q = 0; q < cc_order.size(); ++q) {
              const int c = cc_order[q];
              for (SpMat::InnerIterator itc(JCC, c); itc; ++itc)
                if (itc.row() != c && --pending[itc.row()] == 0) cc_order.push_back(static_cast<int>(itc.row()));
            }
          }
          cc_upwind = static_cast<int>(cc_order.size()) == nc;
        }
        Eigen::MatrixXd CW;  // J_CF J_FF^-1 J_FC, nc x |K|
        if (!K.empty()) {
          if (chol.modifiable()) {
            // On the simplicial LDL' factor (P J_FF P' = L D L'), by sparse
            // substitutions: J_FC's columns have one or two entries, so the
            // forward substitution touches only their reach, and J_CF reads
            // only the film cells next to the cavity, so the backward one
            // only computes those and the rows they depend on (the
            // factor's upper part): a few times cheaper than full solves.
            cholmod_factor* F = chol.factor();
            const int* Lp = static_cast<const int*>(F->p);
            const int* Li = static_cast<const int*>(F->i);
            const int* Lnz = static_cast<const int*>(F->nz);
            const double* Lx = static_cast<const double*>(F->x);
            ensure_pinv(F);
            need.assign(nu, 0);
            for (const auto& t : tcf) need[pinv[t.col()]] = 1;
            need_list.clear();
            for (int j = 0; j < nu; ++j) {
              if (!need[j]) continue;
              need_list.push_back(j);
              for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) need[Li[q]] = 1;
            }
            // Blocks of kCwBlock columns of J_FC at a time, the block's rows
            // contiguous (work: nu x kCwBlock, row-major), so that each
            // factor entry read serves the whole block.
            const int ncols = static_cast<int>(K.size());
            CW.setZero(nc, ncols);
            // (kept zero between uses: each block clears what it wrote)
            if (work.size() != static_cast<Eigen::Index>(nu) * kCwBlock) work.setZero(static_cast<Eigen::Index>(nu) * kCwBlock);
            if (touched.size() != static_cast<std::size_t>(nu)) touched.assign(nu, 0);
            double* w = work.data();
            // a block of nb <= Width columns from k0 (Width: 16, or the
            // multiple of 4 that fits the last columns)
            auto cw_block = [&]<int Width>(int k0, int nb) {
              int j0 = nu;
              touched_list.clear();
              for (int k = 0; k < nb; ++k)
                for (SpMat::InnerIterator itb(JFC, k0 + k); itb; ++itb) {
                  const int j = pinv[itb.row()];
                  w[static_cast<std::size_t>(j) * Width + k] = itb.value();
                  if (!touched[j]) { touched[j] = 1; touched_list.push_back(j); }
                  j0 = std::min(j0, j);
                }
              forward_from_reach<Width>(F, j0, Width, w, touched, touched_list);  // L Z = P B
              for (auto jt = need_list.rbegin(); jt != need_list.rend(); ++jt) {  // L' W = D^-1 Z, needed rows
                const int j = *jt;
                double v[Width];
                const double* zj = w + static_cast<std::size_t>(j) * Width;
                const double dinv = 1 / Lx[Lp[j]];
                for (int k = 0; k < Width; ++k) v[k] = zj[k] * dinv;
                for (int q = Lp[j] + 1; q < Lp[j] + Lnz[j]; ++q) {
                  const double* wi = w + static_cast<std::size_t>(Li[q]) * Width;
                  const double l = Lx[q];
                  for (int k = 0; k < Width; ++k) v[k] -= l * wi[k];
                }
                std::copy(v, v + Width, w + static_cast<std::size_t>(j) * Width);
              }
              for (const auto& t : tcf) {
                const double* wr = w + static_cast<std::size_t>(pinv[t.col()]) * Width;
                for (int k = 0; k < nb; ++k) CW(t.row(), k0 + k) += t.value() * wr[k];
              }
              // clear the rows written: the forward substitution's reach and
              // the backward one's needed rows (a small part of work)
              for (int j : touched_list) {
                std::fill_n(w + static_cast<std::size_t>(j) * Width, Width, 0.0);
                touched[j] = 0;
              }
              for (int j : need_list) std::fill_n(w + static_cast<std::size_t>(j) * Width, Width, 0.0);
            };
            for (int k0 = 0; k0 < ncols; k0 += kCwBlock) {
              const int nb = std::min(kCwBlock, ncols - k0);
              if (nb > 12) cw_block.template operator()<16>(k0, nb);
              else if (nb > 8) cw_block.template operator()<12>(k0, nb);
              else if (nb > 4) cw_block.template operator()<8>(k0, nb);
              else cw_block.template operator()<4>(k0, nb);
            }
          } else {
            Eigen::MatrixXd W = chol.solve(Eigen::MatrixXd(JFC));
            for (int u : cav_cells) W.row(u).setZero();
            CW = JCF * W;
          }
        }
        if (cc_upwind && !K.empty()) {
          // S^-1 = T^-1 + G M^-1 E' T^-1 with T = J_CC, G = T^-1 CW, M = I - E' G
          wood_G = CW;
          cc_solve(wood_G);
          Eigen::MatrixXd M = Eigen::MatrixXd::Identity(CW.cols(), CW.cols());
          for (int k = 0; k < static_cast<int>(K.size()); ++k) M.row(k) -= wood_G.row(cidx[K[k]]);
          wood_lu.compute(M);
          if (!wood_lu.isInvertible()) cc_upwind = false;
        }
        if (!cc_upwind) {
          for (std::size_t k = 0; k < K.size(); ++k)
            for (int r = 0; r < nc; ++r)
              if (CW(r, k) != 0) tcc.emplace_back(r, cidx[K[k]], -CW(r, k));
          SpMat Sc(nc, nc);
          Sc.setFromTriplets(tcc.begin(), tcc.end());
          slu.compute(Sc);
          if (slu.info() != Eigen::Success) { res.message = "JFO cavity Schur complement is singular"; return res; }
        }
        kept = Kept::Schur;
      }
    }
    if (done) { res.converged = true; break; }
    kept_solve(-R, step);
    // Full steps (a primal-dual active-set iteration, which converges in a few
    // steps for such piecewise-linear complementarity systems); after
    // kUndamped iterations without convergence, backtracking on ||R||_2 as a
    // safeguard against cycling.
    constexpr int kUndamped = 12;
    const double r0 = R.norm();
    double t = 1;
    trial = phi + step;
    if (it >= kUndamped) {
      for (int ls = 0; ls < 12; ++ls) {
        trial = phi + t * step;
        eval(trial, Rn, false);
        if (Rn.norm() <= (1 - 1e-4 * t) * r0) break;
        t *= 0.5;
      }
    }
    // A reformation front moves one cell per step (information from the
    // full film reaches only the cavity cell next to it); when steps keep
    // only turning cavity cells full (and none back), extend each such
    // switch upstream along the Couette flow by 2, 4, 8, ... cells. An
    // overshoot is undone at once by the next step (full-film cells below
    // p_cav all turn cavity together), so the front is bracketed in
    // O(log n) steps instead of n.
    {
      int to_film = 0, to_cavity = 0;
      for (int u = 0; u < nu; ++u) {
        const bool was_cav = cidx[u] >= 0, now_cav = trial[u] < 0;
        to_film += was_cav && !now_cav;
        to_cavity += !was_cav && now_cav;
      }
      crawl = (to_film > 0 && to_cavity == 0) ? crawl + 1 : 0;
      if (crawl >= 2 && it < kUndamped) {
        if (upwind.empty()) {  // each unknown's upstream neighbour: the face with the largest Couette inflow
          upwind.assign(nu, -1);
          std::vector<double> best(nu, 0.0);
          for (const InteriorFace& f : D.inner) {
            const int a = D.unknown[f.P], b = D.unknown[f.N];
            if (f.couette > best[b]) { best[b] = f.couette; upwind[b] = a; }
            if (-f.couette > best[a]) { best[a] = -f.couette; upwind[a] = b; }
          }
        }
        const int extend = 1 << std::min(crawl - 1, 12);
        for (int u = 0; u < nu; ++u) {
          if (!(cidx[u] >= 0 && trial[u] >= 0)) continue;
          int v = upwind[u];
          for (int k = 0; k < extend && v >= 0 && trial[v] < 0 && cidx[v] >= 0; ++k, v = upwind[v]) trial[v] = 0.0;
        }
      }
    }
    phi = trial;
    // lagged density at the new pressures
    for (int u = 0; u < nu; ++u) {
      const double p = table.p(psi_cav + std::max(phi[u], 0.0));
      rho[D.cell_of[u]] = pr.fluid.density_kg_per_m3(std::max(p, 0.0), pr.cell_temperature_k(D.cell_of[u]));
    }
  }
  for (int u = 0; u < nu; ++u) {
    x[u] = psi_cav + std::max(phi[u], 0.0);
    theta[D.cell_of[u]] = 1.0 + std::min(phi[u], 0.0) / c_theta;
  }
  if (!res.converged) {
    char m[200];
    std::snprintf(m, sizeof m, "JFO Newton not converged after %d iterations (mass residual %.3g of the flow)",
                  res.iterations, R.lpNorm<Eigen::Infinity>() / scale);
    res.message = m;
  }
  double tmin = 1;
  for (int c : D.cell_of) tmin = std::min(tmin, theta[c]);
  if (res.converged && tmin < -1e-8) {
    res.converged = false;
    res.message = "JFO: negative film fraction " + std::to_string(tmin) + " (starved film?)";
  }
  if (res.converged && with_jacobian) {
    (*with_jacobian)([&](const Eigen::MatrixXd& b, Eigen::MatrixXd& out, std::string* err) {
      kept_solve(b, out);
      if (out.allFinite()) return true;
      if (err) *err = "JFO linear responses: the solve with the complementarity Jacobian gave non-finite values";
      return false;
    });
  }
  return res;
}

FilmSolution solve_swift_stieber(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                                 const std::vector<std::vector<double>>* gap_modes);

}  // namespace

FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                             const std::vector<std::vector<double>>* gap_modes);

// Non-convergence and bad states are statuses, not exceptions: anything thrown
// below (a fluid law handed a non-finite pressure, say) becomes a summary.
FilmSolution solve_film(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                        const std::vector<std::vector<double>>* gap_modes) {
  try {
    if (o.cavitation == CavitationModel::SwiftStieber && o.IsValid(nullptr) && pr.check().empty())
      return solve_swift_stieber(pr, o, modes, gap_modes);
    return solve_film_impl(pr, o, modes, gap_modes);
  } catch (const std::exception& e) {
    FilmSolution S;
    S.summary.status = SolveStatus::NotConverged;
    S.summary.message = std::string("film solve aborted: ") + e.what();
    return S;
  }
}

FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                             const std::vector<std::vector<double>>* gap_modes) {
  const auto t0 = Clock::now();
  FilmSolution S;
  FilmSummary& sum = S.summary;
  std::string err;
  if (!o.IsValid(&err)) { sum.message = "options: " + err; return S; }
  err = pr.check();
  if (!err.empty()) { sum.message = "problem: " + err; return S; }
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();

  Discretization D = discretize(pr, o, &err);
  if (!err.empty()) { sum.message = err; return S; }
  const int nu = static_cast<int>(D.cell_of.size());
  sum.unknowns = nu;
  // Pressures everywhere: Dirichlet cells carry their patch value.
  S.p_pa.assign(G.cells(), 0.0);
  double p_max = 0, p_min = std::numeric_limits<double>::infinity();
  for (double p : pr.patch_pressure_pa) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  for (double p : pr.edge_xi_hi_pressure_pa) if (std::isfinite(p)) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  if (!std::isfinite(p_min)) p_min = 0;
  for (int c = 0; c < G.cells(); ++c)
    S.p_pa[c] = pr.cell_patch[c] >= 0 ? pr.patch_pressure_pa[pr.cell_patch[c]] : p_min;
  if (nu == 0) { sum.status = SolveStatus::Converged; sum.message = "no film cells"; return S; }
  if (D.bnd.empty()) {
    sum.message = "no Dirichlet boundary: pressure level undetermined";
    return S;
  }

  // The Poiseuille matrix (it depends on h only: Kirchhoff transform),
  // assembled and factorised when first needed: a warm-started JFO solve with
  // its exact responses never uses it (a sixth of its time, and the cached
  // factor's memory).
  SpMat A;  // (declared first, so that it outlives the solver: UMFPACK and CG keep a reference to it)
  std::shared_ptr<LinearSolver> solver;
  bool factored = false;
  auto factor = [&](std::string* e) {
    if (factored) return true;
    const auto tf = Clock::now();
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(nu + 2 * D.inner.size());
    std::vector<double> diag(nu, 0.0);
    for (const InteriorFace& f : D.inner) {
      const int a = D.unknown[f.P], b = D.unknown[f.N];
      diag[a] += f.a;
      diag[b] += f.a;
      // lower triangle only for CHOLMOD; full for the others
      if (o.linear_solver == LinearSolverKind::Cholmod) trip.emplace_back(std::max(a, b), std::min(a, b), -f.a);
      else { trip.emplace_back(a, b, -f.a); trip.emplace_back(b, a, -f.a); }
    }
    for (const BoundaryFace& f : D.bnd) diag[D.unknown[f.P]] += f.a;
    for (int u = 0; u < nu; ++u) trip.emplace_back(u, u, diag[u]);
    A.resize(nu, nu);
    A.setFromTriplets(trip.begin(), trip.end());
    sum.assembly_time_in_seconds = seconds_since(tf);
    if (o.linear_solver == LinearSolverKind::Cholmod) solver = cached_cholmod(pattern_key(D));
    else solver = make_solver(o);
    const auto tfac = Clock::now();
    if (!solver->factor(A, e)) return false;
    factored = true;
    sum.factorization_time_in_seconds = seconds_since(tfac);
    return true;
  };

  const double T = pr.temperature_k;
  PsiTable table = cached_table(pr.fluid, T, std::max(2 * p_max, p_max + 2e7));
  std::vector<double> rho(G.cells());
  for (int c = 0; c < G.cells(); ++c) rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
  const double p_scale = std::max(p_max - std::min(p_min, p_max), 1e5);
  const bool constant = pr.fluid.kind == FluidKind::Constant && !std::isfinite(pr.fluid.constant_bulk_modulus_pa);

  Eigen::VectorXd b(nu), x, x_first;
  double change = 0, prev_change = 0, relax = 1.0;
  auto change_grew = [](double now, double before) { return before > 0 && now > 0.7 * before; };
  bool converged = false;
  const auto ts = Clock::now();
  // JFO warm start from a previous solution's pressure and film fraction:
  // the Newton iteration starts there, without the full-film solve.
  const bool warm = o.cavitation == CavitationModel::MassConserving &&
                    pr.initial_pressure_pa.size() == static_cast<std::size_t>(G.cells()) &&
                    pr.initial_theta.size() == static_cast<std::size_t>(G.cells()) &&
                    std::all_of(D.cell_of.begin(), D.cell_of.end(), [&](int c) { return std::isfinite(pr.initial_pressure_pa[c]); });
  if (warm) {
    double p_top = 0;
    for (int c : D.cell_of) p_top = std::max(p_top, pr.initial_pressure_pa[c]);
    if (p_top > table.p_hi()) table.build(pr.fluid, T, 2 * p_top);
    x.resize(nu);
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      S.p_pa[c] = pr.initial_pressure_pa[c];
      x[u] = table.psi(S.p_pa[c]);
      rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
    }
    converged = true;
  }
  for (int it = 0; !warm && it < o.max_picard_iterations; ++it) {
    sum.picard_iterations = it + 1;
    b.setZero();
    for (const InteriorFace& f : D.inner) {
      const double m = 0.5 * (rho[f.P] + rho[f.N]) * f.couette;
      b[D.unknown[f.P]] -= m;
      b[D.unknown[f.N]] += m;
    }
    for (const BoundaryFace& f : D.bnd) {
      const int u = D.unknown[f.P];
      b[u] += f.a * table.psi(f.p_face) - rho[f.P] * f.couette;
    }
    for (int u = 0; u < nu; ++u) b[u] -= rho[D.cell_of[u]] * D.squeeze[u];
    if (!factor(&err) || !solver->solve(b, x, &sum.linear_iterations, &err)) {
      sum.status = SolveStatus::LinearSolverFailed;
      sum.message = err;
      sum.wall_time_in_seconds = seconds_since(t0);
      return S;
    }
    const double last_change = change;
    change = 0;
    double p_top = 0;
    // Under-relax the density when the iteration stops contracting (strong
    // hydrodynamic pressures at small gaps amplify density changes).
    if (it > 1 && change_grew(last_change, prev_change)) relax = std::max(0.05, 0.5 * relax);
    prev_change = last_change;
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      const double p = table.p(x[u]);
      change = std::max(change, std::abs(p - S.p_pa[c]));
      S.p_pa[c] = p;
      p_top = std::max(p_top, p);
      rho[c] += relax * (pr.fluid.density_kg_per_m3(std::max(p, 0.0), pr.cell_temperature_k(c)) - rho[c]);
    }
    if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
      // Picard diverging: restart Newton (below) from the first iterate, or,
      // if the very first solve diverged, from the lowest patch pressure.
      if (x_first.size() == x.size()) x = x_first;
      else x.setConstant(table.psi(p_min));
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        S.p_pa[c] = table.p(x[u]);
        rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
      }
      change = 0;
      break;
    }
    if (it == 0) x_first = x;
    if (p_top > table.p_hi()) {  // hydrodynamic peak beyond the table: widen it and go on
      table.build(pr.fluid, T, 2 * p_top);
      continue;
    }
    if (constant || (it > 0 && change <= o.picard_tolerance * p_scale)) { converged = true; break; }
    // (a stalled iteration goes on to the Newton fallback below)
  }
  if (!converged && !constant && std::isfinite(change)) {
    // The density iteration stalls where the Couette flux's density changes
    // dominate the pressure flow (compressible films of a few hundred nm):
    // Newton on the coupled system, d rho/d Psi = kappa mu, with UMFPACK.
    std::vector<double> psi_d(D.bnd.size());
    for (std::size_t k = 0; k < D.bnd.size(); ++k) psi_d[k] = table.psi(D.bnd[k].p_face);
    auto state = [&](const Eigen::VectorXd& v, std::vector<double>& rh, std::vector<double>& drh) {
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        const double p = std::max(table.p(v[u]), 0.0);
        const double Tc = pr.cell_temperature_k(c);
        rh[c] = pr.fluid.density_kg_per_m3(p, Tc);
        drh[c] = pr.fluid.compressibility_per_pa(p, Tc) * rh[c] / table.slope_at(p);
      }
    };
    std::vector<double> rh(G.cells()), drh(G.cells());
    for (int c = 0; c < G.cells(); ++c) rh[c] = rho[c];
    auto residual = [&](const Eigen::VectorXd& v, const std::vector<double>& r, Eigen::VectorXd& R) {
      R.setZero(nu);
      for (const InteriorFace& f : D.inner) {
        const int a = D.unknown[f.P], b2 = D.unknown[f.N];
        const double m = f.a * (v[a] - v[b2]) + 0.5 * (r[f.P] + r[f.N]) * f.couette;
        R[a] += m;
        R[b2] -= m;
      }
      for (std::size_t k = 0; k < D.bnd.size(); ++k) {
        const BoundaryFace& f = D.bnd[k];
        R[D.unknown[f.P]] += f.a * (v[D.unknown[f.P]] - psi_d[k]) + r[f.P] * f.couette;
      }
      for (int u = 0; u < nu; ++u) R[u] += r[D.cell_of[u]] * D.squeeze[u];
    };
    double flow = 0;
    for (std::size_t k = 0; k < D.bnd.size(); ++k) flow += std::abs(D.bnd[k].a * (x[D.unknown[D.bnd[k].P]] - psi_d[k]));
    flow = std::max(flow, 1e-300);
    Eigen::UmfPackLU<SpMat> lu;
    std::vector<Eigen::Triplet<double>> jt;
    Eigen::VectorXd R(nu), Rt(nu), xt(nu);
    for (int it = 0; it < o.max_newton_iterations; ++it) {
      state(x, rh, drh);
      residual(x, rh, R);
      if (R.lpNorm<Eigen::Infinity>() <= o.newton_tolerance * flow) { converged = true; break; }
      jt.clear();
      for (const InteriorFace& f : D.inner) {
        const int a = D.unknown[f.P], b2 = D.unknown[f.N];
        const double ja = f.a + 0.5 * f.couette * drh[f.P], jb = -f.a + 0.5 * f.couette * drh[f.N];
        jt.emplace_back(a, a, ja); jt.emplace_back(a, b2, jb);
        jt.emplace_back(b2, a, -ja); jt.emplace_back(b2, b2, -jb);
      }
      for (const BoundaryFace& f : D.bnd) {
        const int a = D.unknown[f.P];
        jt.emplace_back(a, a, f.a + f.couette * drh[f.P]);
      }
      for (int u = 0; u < nu; ++u) jt.emplace_back(u, u, D.squeeze[u] * drh[D.cell_of[u]]);
      SpMat J(nu, nu);
      J.setFromTriplets(jt.begin(), jt.end());
      lu.compute(J);
      if (lu.info() != Eigen::Success) break;
      const Eigen::VectorXd mr = -R;
      const Eigen::VectorXd dx = lu.solve(mr);
      double t = 1;
      const double r0 = R.norm();
      for (int ls = 0; ls < 10; ++ls, t *= 0.5) {
        xt = x + t * dx;
        std::vector<double> rt(rh), dt2(drh);
        state(xt, rt, dt2);
        residual(xt, rt, Rt);
        if (Rt.norm() < r0) break;
      }
      x = xt;
      ++sum.picard_iterations;
    }
    if (!converged) {
      char m[160];
      std::snprintf(m, sizeof m, "density iteration (Picard, then Newton) stopped after %d iterations", sum.picard_iterations);
      sum.message = m;
    }
    double p_top = 0;
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      S.p_pa[c] = table.p(x[u]);
      p_top = std::max(p_top, S.p_pa[c]);
      rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
    }
    if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
      char m[200];
      std::snprintf(m, sizeof m, "film pressure %.3g Pa exceeds %.0e Pa: the gap closes (asperity contact must carry the load)", p_top, kMaxFilmPressure_Pa);
      sum.status = SolveStatus::NotConverged;
      sum.message = m;
      sum.wall_time_in_seconds = seconds_since(t0);
      return S;
    }
  }
  std::vector<double> theta(G.cells(), 1.0);
  // The linear responses of the converged film to the squeeze and gap modes
  // (the implicit step's Jacobian), by `solve` with the Jacobian of the
  // solution's equations: the full-film system's, or with JFO the
  // complementarity system's at the solution's cavity set (dp = 0 in the
  // cavity, where theta takes the change; the full-film system instead lets
  // those cells' pressures move, and the stiffness of a cavitating film was
  // then off by enough to cost the period-map Newton a march period).
  bool responses_done = false, responses_failed = false;
  auto responses = [&](const LinearSolve& solve) {
    responses_done = true;
    S.squeeze_response_pa.clear();
    S.gap_response_pa.clear();
    const std::size_t n_sq = modes ? modes->size() : 0, n_gap = gap_modes ? gap_modes->size() : 0;
    for (std::size_t k = 0; k < n_sq + n_gap; ++k)
      if ((k < n_sq ? (*modes)[k] : (*gap_modes)[k - n_sq]).size() != static_cast<std::size_t>(G.cells())) {
        sum.status = SolveStatus::InvalidInput;
        responses_failed = true;
        sum.message = k < n_sq ? "squeeze mode has the wrong size" : "gap mode has the wrong size";
        return;
      }
    if (n_sq + n_gap == 0) return;
    // All right-hand sides first, then one solve of them together (the
    // factors are read once per block of columns, not once per column).
    Eigen::MatrixXd B(nu, static_cast<Eigen::Index>(n_sq + n_gap)), X;
    // squeeze modes: the squeeze term's change
    for (std::size_t k = 0; k < n_sq; ++k) {
      const auto& mode = (*modes)[k];
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        B(u, k) = -rho[c] * D.coef[c].phic * mode[c] * D.area[u] * theta[c];
      }
    }
    // gap modes: d(residual)/dh . mode, from the face and cell coefficient
    // derivatives; A dPsi = -that
    Eigen::VectorXd r(nu);
    for (std::size_t k = 0; k < n_gap; ++k) {
      const auto& mode = (*gap_modes)[k];
      r.setZero();
      for (const InteriorFace& f : D.inner) {
        const CellCoef &P = D.coef[f.P], &N = D.coef[f.N];
        const double wP = f.dP / P.k, wN = f.dN / N.k, W = wP + wN;
        const double dkP = P.dk * mode[f.P], dkN = N.dk * mode[f.N];
        const double da = f.a * f.a / f.L * (f.dP / (P.k * P.k) * dkP + f.dN / (N.k * N.k) * dkN);
        const double htf = (wP * P.ht + wN * N.ht) / W;
        const double dwP = -f.dP / (P.k * P.k) * dkP, dwN = -f.dN / (N.k * N.k) * dkN;
        const double dht = (wP * P.dht * mode[f.P] + wN * N.dht * mode[f.N] + dwP * (P.ht - htf) + dwN * (N.ht - htf)) / W;
        const int a = D.unknown[f.P], bn = D.unknown[f.N];
        const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
        const double m = da * (x[a] - x[bn]) + 0.5 * (rho[f.P] + rho[f.N]) * 0.5 * f.un * f.L * dht * th;
        r[a] += m;
        r[bn] -= m;
      }
      for (const BoundaryFace& f : D.bnd) {
        const CellCoef& P = D.coef[f.P];
        const int a = D.unknown[f.P];
        const double da = f.L * P.dk * mode[f.P] / f.dP;
        const double th = f.couette >= 0 ? theta[f.P] : 1.0;
        r[a] += da * (x[a] - table.psi(f.p_face)) + rho[f.P] * 0.5 * f.un * f.L * P.dht * mode[f.P] * th;
      }
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
        r[u] += rho[c] * D.coef[c].dphic * mode[c] * dh * D.area[u] * theta[c];
      }
      B.col(static_cast<Eigen::Index>(n_sq + k)) = -r;
    }
    if (!solve(B, X, &err)) {
      sum.status = SolveStatus::LinearSolverFailed;
      responses_failed = true;
      sum.message = err;
      return;
    }
    std::vector<double> mu_over_rho(nu);  // dp/dPsi per unknown
    for (int u = 0; u < nu; ++u) mu_over_rho[u] = 1.0 / table.slope_at(table.p(x[u]));
    for (std::size_t k = 0; k < n_sq + n_gap; ++k) {
      std::vector<double> dp(G.cells(), 0.0);
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        if (theta[c] < 1 - 1e-12) continue;  // cavity: p held at p_cav
        dp[c] = X(u, static_cast<Eigen::Index>(k)) * mu_over_rho[u];
      }
      (k < n_sq ? S.squeeze_response_pa : S.gap_response_pa).push_back(std::move(dp));
    }
  };
  if (converged && o.cavitation == CavitationModel::MassConserving) {
    const std::function<void(const LinearSolve&)> hook = responses;
    const JfoResult jr = solve_jfo(pr, D, table, o, rho, x, theta,
                                     (modes || gap_modes) && o.jfo_exact_responses ? &hook : nullptr);
    if (!jr.converged && warm) {  // retry from the full-film solution
      FilmProblem cold = pr;
      cold.initial_pressure_pa.clear();
      FilmSolution retry = solve_film_impl(cold, o, modes, gap_modes);
      retry.summary.wall_time_in_seconds = seconds_since(t0);
      return retry;
    }
    if (jr.converged) {
      // A peak beyond the Kirchhoff table (linear beyond its end, where
      // Psi is not) is solved again from this solution with the table
      // widened to it (as the full-film iteration does).
      double p_top = 0;
      for (int u = 0; u < nu; ++u) p_top = std::max(p_top, table.p(x[u]));
      if (p_top > table.p_hi() && p_top <= kMaxFilmPressure_Pa) {
        FilmProblem again = pr;
        again.initial_theta = theta;
        again.initial_pressure_pa.assign(G.cells(), 0.0);
        for (int u = 0; u < nu; ++u) again.initial_pressure_pa[D.cell_of[u]] = table.p(x[u]);
        FilmSolution widened = solve_film_impl(again, o, modes, gap_modes);
        widened.summary.wall_time_in_seconds = seconds_since(t0);
        return widened;
      }
    }
    sum.newton_iterations = jr.iterations;
    sum.jfo_row_updates = jr.row_updates;
    if (!jr.converged) { converged = false; sum.message = jr.message; }
    for (int u = 0; u < nu; ++u) S.p_pa[D.cell_of[u]] = table.p(x[u]);
  }
  if ((modes || gap_modes) && converged && !responses_done)
    responses([&](const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* e) {
      if (!factor(e)) return false;
      X.resize(B.rows(), B.cols());
      Eigen::VectorXd xc;
      for (Eigen::Index j = 0; j < B.cols(); ++j) {
        xc.resize(0);  // (no initial guess for an iterative solver)
        if (!solver->solve(B.col(j), xc, &sum.linear_iterations, e)) return false;
        X.col(j) = xc;
      }
      return true;
    });
  if (responses_failed) return S;
  sum.solve_time_in_seconds = seconds_since(ts);
  S.theta = theta;
  S.cavitated.assign(G.cells(), 0);
  for (int c : D.cell_of)
    if (theta[c] < 1 - 1e-12) { S.cavitated[c] = 1; ++sum.cavitated_cells; }

  // Fluxes, squeeze and the discrete mass balance with the final density and
  // film fraction (Couette flux carries theta from the upstream cell).
  S.patch_mass_flow_kg_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_volume_flow_m3_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_pressure_flow_w.assign(pr.patch_pressure_pa.size(), 0.0);
  std::vector<double> imbalance(nu, 0.0);
  S.face_mass_flow_kg_per_s.assign(4 * static_cast<std::size_t>(G.cells()), 0.0);
  S.poiseuille_dissipation_w.assign(G.cells(), 0.0);
  S.cell_squeeze_mass_kg_per_s.assign(G.cells(), 0.0);
  double scale = 0;
  for (const InteriorFace& f : D.inner) {
    const int a = D.unknown[f.P], bb = D.unknown[f.N];
    const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
    const double mp = f.a * (x[a] - x[bb]);
    const double m = mp + 0.5 * (rho[f.P] + rho[f.N]) * f.couette * th;
    imbalance[a] += m;
    imbalance[bb] -= m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.N) + f.sN] -= m;
    const double w = mp / (0.5 * (rho[f.P] + rho[f.N])) * (S.p_pa[f.P] - S.p_pa[f.N]);  // Q_pressure dp >= 0
    S.poiseuille_dissipation_w[f.P] += 0.5 * w;
    S.poiseuille_dissipation_w[f.N] += 0.5 * w;
  }
  for (const BoundaryFace& f : D.bnd) {
    const int u = D.unknown[f.P];
    const double mp = f.a * (x[u] - table.psi(f.p_face));
    const double m = mp + rho[f.P] * f.couette * (f.couette >= 0 ? theta[f.P] : 1.0);
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.poiseuille_dissipation_w[f.P] += mp / rho[f.P] * (S.p_pa[f.P] - f.p_face);
    imbalance[u] += m;
    S.patch_mass_flow_kg_per_s[f.patch] += m;
    S.patch_volume_flow_m3_per_s[f.patch] += m / rho[f.P];
    S.patch_pressure_flow_w[f.patch] += f.p_face * m / rho[f.P];
    scale += std::abs(m);
  }
  double sq_scale = 0;
  for (int u = 0; u < nu; ++u) {
    const double m = rho[D.cell_of[u]] * D.squeeze[u] * theta[D.cell_of[u]];
    imbalance[u] += m;
    S.cell_squeeze_mass_kg_per_s[D.cell_of[u]] = m;
    S.squeeze_mass_rate_kg_per_s += m;
    sq_scale += std::abs(m);
  }
  double net = S.squeeze_mass_rate_kg_per_s;
  for (double m : S.patch_mass_flow_kg_per_s) net += m;
  S.net_mass_error_kg_per_s = net;
  const double flow_scale = std::max(0.5 * scale + sq_scale, 1e-300);
  double rmax = 0;
  for (double r : imbalance) rmax = std::max(rmax, std::abs(r));
  sum.residual = rmax / flow_scale;

  // Properties and pressure gradient per film cell.
  S.rho_kg_per_m3.assign(G.cells(), 0.0);
  S.mu_pa_s.assign(G.cells(), 0.0);
  {
    // (a patch's cells share its pressure and temperature: the laws are
    // evaluated once per run of cells in the same state)
    // (the viscosity law's temperature part: the discretisation's for the
    // film cells with a temperature field, else once per temperature)
    const std::vector<double>* part = D.temperature ? &D.temperature->viscosity_part : nullptr;
    double last_p = std::numeric_limits<double>::quiet_NaN(), last_T = last_p, rho_c = 0, mu_c = 0;
    double part_T = last_p, part_at_T = 0;
    for (int c = 0; c < G.cells(); ++c) {
      const double p = std::max(S.p_pa[c], 0.0);
      const double Tc = pr.cell_temperature_k(c);
      if (!(p == last_p && Tc == last_T)) {
        rho_c = pr.fluid.density_kg_per_m3(p, Tc);
        double part_c;
        if (part && D.unknown[c] >= 0) {
          part_c = (*part)[D.unknown[c]];
        } else {
          if (!(Tc == part_T)) { part_at_T = pr.fluid.viscosity_temperature_part(Tc); part_T = Tc; }
          part_c = part_at_T;
        }
        mu_c = pr.fluid.viscosity_from_parts(p, rho_c, part_c);
        last_p = p;
        last_T = Tc;
      }
      S.rho_kg_per_m3[c] = rho_c;
      S.mu_pa_s[c] = mu_c;
    }
  }
  S.dpdxi_pa_per_m.assign(G.cells(), 0.0);
  S.dpdeta_pa_per_m.assign(G.cells(), 0.0);
  {
    // face pressure towards neighbour: film -> linear interpolation, Dirichlet -> its value, wall -> own
    auto face_p = [&](int c, int N, int edge_label, double dP, double dN, double p_override) {
      if (N >= 0 && pr.cell_patch[N] == kFilmCell) return S.p_pa[c] + (S.p_pa[N] - S.p_pa[c]) * dP / (dP + dN);
      const int label = N >= 0 ? pr.cell_patch[N] : edge_label;
      if (label == kWallCell) return S.p_pa[c];
      return std::isnan(p_override) ? pr.patch_pressure_pa[label] : p_override;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int c : D.cell_of) {
      const int i = c % nx, j = c / nx;
      const double dxi = G.d_xi(i);
      const double plo = i > 0 ? face_p(c, c - 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i - 1), nan)
                               : face_p(c, -1, pr.edge_xi_lo[j], 0, 0, nan);
      const double phi = i < nx - 1 ? face_p(c, c + 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i + 1), nan)
                                    : face_p(c, -1, pr.edge_xi_hi[j], 0, 0,
                                             pr.edge_xi_hi_pressure_pa.empty() ? nan : pr.edge_xi_hi_pressure_pa[j]);
      const int Nlo = G.neighbour(c, 2), Nhi = G.neighbour(c, 3);
      const double qlo = face_p(c, Nlo, Nlo < 0 ? pr.edge_eta_lo[i] : 0, 0.5, 0.5, nan);
      const double qhi = face_p(c, Nhi, Nhi < 0 ? pr.edge_eta_hi[i] : 0, 0.5, 0.5, nan);
      S.dpdxi_pa_per_m[c] = (phi - plo) / dxi;
      S.dpdeta_pa_per_m[c] = (qhi - qlo) / G.eta_spacing(i);
    }
  }
  sum.status = converged ? SolveStatus::Converged : SolveStatus::NotConverged;
  if (!converged && sum.message.empty()) {
    char m[160];
    std::snprintf(m, sizeof m, "density iteration stopped after %d iterations, last change %.3g Pa", sum.picard_iterations, change);
    sum.message = m;
  }
  sum.wall_time_in_seconds = seconds_since(t0);
  return S;
}

namespace {

// Swift-Stieber (Reynolds condition): solve, clamp every film cell whose
// pressure fell below p_cav at p_cav (as an extra Dirichlet patch), re-solve,
// until no free cell is below p_cav. Not mass conserving: the flow absorbed
// by the clamped cells is the net flow error it reports.
FilmSolution solve_swift_stieber(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                                 const std::vector<std::vector<double>>* gap_modes) {
  const auto t0 = Clock::now();
  FilmProblem q = pr;
  const int np = static_cast<int>(pr.patch_pressure_pa.size());
  q.patch_pressure_pa.push_back(pr.fluid.cavitation_pressure_pa);  // the clamp patch
  FilmOptions oi = o;
  oi.cavitation = CavitationModel::None;
  FilmSolution S;
  int rounds = 0;
  for (; rounds < o.max_clamp_iterations; ++rounds) {
    S = solve_film(q, oi, modes, gap_modes);
    if (S.p_pa.empty() || S.patch_mass_flow_kg_per_s.empty()) break;
    int added = 0;
    for (int c = 0; c < q.grid->cells(); ++c)
      if (q.cell_patch[c] == kFilmCell && S.p_pa[c] < pr.fluid.cavitation_pressure_pa) { q.cell_patch[c] = np; ++added; }
    if (!added) break;
  }
  FilmSummary& sum = S.summary;
  sum.newton_iterations = rounds + 1;
  if (rounds >= o.max_clamp_iterations && sum.ok()) {
    sum.status = SolveStatus::NotConverged;
    sum.message = "Swift-Stieber clamping did not settle in " + std::to_string(o.max_clamp_iterations) + " re-solves";
  }
  // Back to the caller's patches; clamped cells are cavitated film cells.
  if (!S.patch_mass_flow_kg_per_s.empty()) {
    S.patch_mass_flow_kg_per_s.pop_back();
    S.patch_volume_flow_m3_per_s.pop_back();
    S.patch_pressure_flow_w.pop_back();
  }
  S.cavitated.assign(pr.grid->cells(), 0);
  S.theta.assign(pr.grid->cells(), 1.0);
  sum.cavitated_cells = 0;
  double clamped_squeeze = 0;
  for (int c = 0; c < pr.grid->cells(); ++c)
    if (q.cell_patch[c] == np) {
      S.cavitated[c] = 1;
      ++sum.cavitated_cells;
      const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
      clamped_squeeze += S.rho_kg_per_m3[c] * dh * pr.film_area(c);
    }
  // net = real patch flows + squeeze of every film cell (the clamp patch's inflow is the error)
  double net = S.squeeze_mass_rate_kg_per_s + clamped_squeeze;
  for (double m : S.patch_mass_flow_kg_per_s) net += m;
  S.net_mass_error_kg_per_s = net;
  S.squeeze_mass_rate_kg_per_s += clamped_squeeze;
  sum.wall_time_in_seconds = seconds_since(t0);
  return S;
}

}  // namespace

ShearField film_shear(const FilmProblem& pr, const FilmSolution& S, const FilmOptions& o) {
  const StructuredGrid& G = *pr.grid;
  ShearField F;
  F.tau_xi_pa.assign(G.cells(), 0.0);
  F.tau_eta_pa.assign(G.cells(), 0.0);
  const double sigma = o.flow_factors ? std::hypot(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double ratio = o.flow_factors ? flow::roughness_ratio(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double floor = std::max(o.h_floor_m, o.h_floor_sigma_fraction * sigma);
  for (int c = 0; c < G.cells(); ++c) {
    if (pr.cell_patch[c] != kFilmCell) continue;
    const double h = std::max(pr.h_m[c], floor);
    const double H = sigma > 0 ? h / sigma : std::numeric_limits<double>::infinity();
    const double fp = flow::phi_fp(H), ff = flow::phi_f(H), ffs = ratio * flow::Phi_fs(H);
    const double mu = S.mu_pa_s[c];
    const double ux = pr.u_xi_m_per_s.empty() ? 0.0 : pr.u_xi_m_per_s[c];
    const double ue = pr.u_eta_m_per_s.empty() ? 0.0 : pr.u_eta_m_per_s[c];
    F.tau_xi_pa[c] = -0.5 * h * fp * S.dpdxi_pa_per_m[c] - mu * (ff - ffs) * ux / h;
    F.tau_eta_pa[c] = -0.5 * h * fp * S.dpdeta_pa_per_m[c] - mu * (ff - ffs) * ue / h;
    F.power_loss_w -= (F.tau_xi_pa[c] * ux + F.tau_eta_pa[c] * ue) * pr.film_area(c);
  }
  return F;
}

FilmForce film_force(const FilmProblem& pr, const FilmSolution& S, double p_ref) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();
  FilmForce f;
  for (int c = 0; c < G.cells(); ++c) {
    if (pr.cell_patch[c] != kFilmCell) continue;
    const int i = c % nx, j = c / nx;
    const double dF = (S.p_pa[c] - p_ref) * pr.film_area(c);
    double x = G.xi_c(i), y = G.eta_c(j);
    if (G.coords == Coords::Polar) { const double r = x; x = r * std::cos(y); y = r * std::sin(y); }
    f.force_n += dF;
    f.x_m += dF * x;
    f.y_m += dF * y;
  }
  if (f.force_n != 0) { f.x_m /= f.force_n; f.y_m /= f.force_n; }
  return f;
}

}  // namespace egm
