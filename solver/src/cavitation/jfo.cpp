// The JFO cavitation solver (docs/model.md §5): see jfo.hpp.
#include "cavitation/jfo.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cavitation/jfo_pattern.hpp"
#include "film/per_thread_cache.hpp"

namespace egm::cavitation {
namespace {

using film::BoundaryFace;
using film::InteriorFace;
using film::pattern_key;
using film::per_thread_cached;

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

}  // namespace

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

}  // namespace egm::cavitation
