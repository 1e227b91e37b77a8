// The Schur-complement solves of the JFO Newton systems (docs/model.md §5):
// see jfo_schur.hpp.
#include "cavitation/jfo_schur.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

#include "film/per_thread_cache.hpp"

namespace egm::cavitation {
namespace {

using film::BoundaryFace;
using film::InteriorFace;

// A simplicial LDL' factor's arrays: unit L by columns, each column's
// diagonal entry first (holding D).
struct LdlFactor {
  const int* p;
  const int* i;
  const int* nz;
  const double* x;
  explicit LdlFactor(const cholmod_factor* F)
      : p(static_cast<const int*>(F->p)), i(static_cast<const int*>(F->i)), nz(static_cast<const int*>(F->nz)),
        x(static_cast<const double*>(F->x)) {}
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

// z = D^-1 L^-1 z on all n rows (z: n x m, row-major). Width: m at compile
// time, or 0.
template <int Width>
void ldl_forward_all(const LdlFactor& L, int n, int m_runtime, double* z) {
  const int m = Width > 0 ? Width : m_runtime;
  for (int j = 0; j < n; ++j) {  // L z = P r_F
    const double* zj = z + static_cast<std::size_t>(j) * m;
    for (int q = L.p[j] + 1; q < L.p[j] + L.nz[j]; ++q) {
      double* zi = z + static_cast<std::size_t>(L.i[q]) * m;
      const double l = L.x[q];
      for (int k = 0; k < m; ++k) zi[k] -= l * zj[k];
    }
  }
  for (int j = 0; j < n; ++j) {
    const double d = L.x[L.p[j]];
    for (int k = 0; k < m; ++k) z[static_cast<std::size_t>(j) * m + k] /= d;
  }
}

// v = L'^-1 z on the rows `rows` alone (ascending, closed under the rows
// each depends on: the needed rows of the Schur products).
template <int Width>
void ldl_backward_rows(const LdlFactor& L, const std::vector<int>& rows, int m_runtime, const double* z, double* v) {
  const int m = Width > 0 ? Width : m_runtime;
  for (auto jt = rows.rbegin(); jt != rows.rend(); ++jt) {
    const int j = *jt;
    double* vj = v + static_cast<std::size_t>(j) * m;
    const double* zj = z + static_cast<std::size_t>(j) * m;
    for (int k = 0; k < m; ++k) vj[k] = zj[k];
    for (int q = L.p[j] + 1; q < L.p[j] + L.nz[j]; ++q) {
      const double* vi = v + static_cast<std::size_t>(L.i[q]) * m;
      const double l = L.x[q];
      for (int k = 0; k < m; ++k) vj[k] -= l * vi[k];
    }
  }
}

// z = L'^-1 z on all n rows, in place.
template <int Width>
void ldl_backward_all(const LdlFactor& L, int n, int m_runtime, double* z) {
  const int m = Width > 0 ? Width : m_runtime;
  for (int j = n - 1; j >= 0; --j) {  // L' x = z, in place
    double* zj = z + static_cast<std::size_t>(j) * m;
    for (int q = L.p[j] + 1; q < L.p[j] + L.nz[j]; ++q) {
      const double* zi = z + static_cast<std::size_t>(L.i[q]) * m;
      const double l = L.x[q];
      for (int k = 0; k < m; ++k) zj[k] -= l * zi[k];
    }
  }
}

}  // namespace

JfoSchur::JfoSchur(const film::Discretization& D, JfoPattern& pattern, const FilmOptions& o)
    : D_(D), pattern_(pattern), o_(o), nu_(static_cast<int>(D.cell_of.size())), diag_a_(nu_, 0.0),
      cached_(film::per_thread_cached<JfoCholmod>(film::pattern_key(D))), chol_(cached_->chol),
      rcol_(nullptr, FreeSparse{&chol_.cholmod()}) {
  for (const InteriorFace& f : D.inner) { diag_a_[D.unknown[f.P]] += f.a; diag_a_[D.unknown[f.N]] += f.a; }
  for (const BoundaryFace& f : D.bnd) diag_a_[D.unknown[f.P]] += f.a;
  lu_.umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
  cav_.index.resize(nu_);
}

bool JfoSchur::classify(const Eigen::VectorXd& phi) {
  // full-film (F) and cavity (C) cells
  cav_.size = 0;
  cav_.cells.clear();
  for (int u = 0; u < nu_; ++u) {
    if (phi[u] >= 0) cav_.index[u] = -1;
    else { cav_.index[u] = cav_.size++; cav_.cells.push_back(u); }
  }
  return kept_ == Kept::None || cav_.index != prev_index_;
}

bool JfoSchur::factorize(std::string* message) {
  if (!update_full_film_block(message)) return false;
  prev_index_ = cav_.index;
  if (cav_.size == 0) {
    kept_ = Kept::Full;
    return true;
  }
  // Many cavity columns feeding full-film rows make the Schur complement
  // dearer than one sparse LU of the whole Jacobian.
  const int nk = count_feeding_columns();
  if (nk > kMaxSchurColumns && nk > cav_.size / 2) return factorize_lu(message);
  build_blocks();
  order_upwind();
  Eigen::MatrixXd CW;  // J_CF J_FF^-1 J_FC, nc x |K|
  cavity_film_product(CW);
  if (cc_upwind_ && !K_.empty()) prepare_woodbury(CW);
  if (!cc_upwind_ && !factorize_schur_lu(CW, message)) return false;
  kept_ = Kept::Schur;
  return true;
}

// A few cells changing side: delete their rows from the factorisation (new
// cavity cells) and add them back (new full-film cells), each a rank-2
// update; many: factorise afresh.
bool JfoSchur::update_full_film_block(std::string* message) {
  int changed = 0;
  if (kept_ != Kept::None)
    for (int u = 0; u < nu_; ++u) changed += (cav_.index[u] < 0) != (prev_index_[u] < 0);
  if (kept_ != Kept::None && changed <= o_.jfo_row_update_limit && chol_.modifiable()) return update_rows(message);
  return refactorize(message);
}

bool JfoSchur::update_rows(std::string* message) {
  const std::vector<int>& cidx = cav_.index;
  const int nu = nu_;
  cholmod_factor* F = chol_.factor();
  cholmod_common& cc = chol_.cholmod();
  ensure_pinv(F);
  bool ok = true;
  std::vector<char> present(nu);
  for (int u = 0; u < nu; ++u) present[u] = prev_index_[u] < 0;
  for (int u = 0; u < nu && ok; ++u)
    if (cidx[u] >= 0 && present[u]) { ok = cholmod_rowdel(pinv_[u], nullptr, F, &cc) != 0; present[u] = 0; }
  for (int u = 0; u < nu && ok; ++u) {
    if (cidx[u] >= 0 || present[u]) continue;
    if (!rcol_) rcol_.reset(cholmod_allocate_sparse(nu, 1, 16, 0, 1, 0, CHOLMOD_REAL, &cc));
    if (!rcol_) { ok = false; break; }
    int* ri = static_cast<int*>(rcol_->i);
    double* rx = static_cast<double*>(rcol_->x);
    int nz = 0;
    ri[nz] = pinv_[u]; rx[nz++] = diag_a_[u];
    for (int q = pattern_.start[u]; q < pattern_.start[u + 1] && nz < 16; ++q) {
      const auto [v, k] = pattern_.adj[q];
      if (!present[v]) continue;
      // two faces to the same neighbour: one entry, their sum
      if (q > pattern_.start[u] && pattern_.adj[q - 1].first == v) { rx[nz - 1] -= D_.inner[k].a; continue; }
      ri[nz] = pinv_[v];
      rx[nz++] = -D_.inner[k].a;
    }
    static_cast<int*>(rcol_->p)[0] = 0;
    static_cast<int*>(rcol_->p)[1] = nz;
    ok = cholmod_rowadd(pinv_[u], rcol_.get(), F, &cc) != 0;
    present[u] = 1;
  }
  if (!ok) { *message = "CHOLMOD row update of the JFO full-film block failed"; return false; }
  ++row_updates_;
  return true;
}

bool JfoSchur::refactorize(std::string* message) {
  const std::vector<int>& cidx = cav_.index;
  SpMat& L = pattern_.L;
  double* lv = L.valuePtr();
  std::fill(lv, lv + L.nonZeros(), 0.0);  // (+=: two faces may join the same two cells)
  for (std::size_t k = 0; k < D_.inner.size(); ++k) {
    const int a = D_.unknown[D_.inner[k].P], b = D_.unknown[D_.inner[k].N];
    if (cidx[a] < 0 && cidx[b] < 0) lv[pattern_.l_face[k]] -= D_.inner[k].a;
  }
  for (int u = 0; u < nu_; ++u) lv[pattern_.l_diag[u]] = cidx[u] < 0 ? diag_a_[u] : 1.0;
  if (!cached_->analysed) { chol_.analyzePattern(L); cached_->analysed = true; }
  chol_.factorize(L);
  if (chol_.info() != Eigen::Success) { *message = "CHOLMOD factorization of the JFO full-film block failed"; return false; }
  return true;
}

// The cavity columns of J with an entry in a full-film row.
int JfoSchur::count_feeding_columns() const {
  const std::vector<int>& cidx = cav_.index;
  const SpMat& J = pattern_.J;
  int nk = 0;
  for (int col = 0; col < nu_; ++col) {
    if (cidx[col] < 0) continue;
    for (SpMat::InnerIterator itj(J, col); itj; ++itj)
      if (itj.value() != 0 && cidx[itj.row()] < 0) { nk++; break; }
  }
  return nk;
}

bool JfoSchur::factorize_lu(std::string* message) {
  const SpMat& J = pattern_.J;
  if (!lu_analysed_) { lu_.analyzePattern(J); lu_analysed_ = true; }
  lu_.factorize(J);
  if (lu_.info() != Eigen::Success) { *message = "UMFPACK factorization of the JFO Jacobian failed"; return false; }
  kept_ = Kept::Lu;
  return true;
}

// Blocks from J (column-major): J_FC columns K, J_CF and J_CC.
void JfoSchur::build_blocks() {
  const std::vector<int>& cidx = cav_.index;
  const int nu = nu_, nc = cav_.size;
  const SpMat& J = pattern_.J;
  K_.clear();
  std::vector<int> kpos(nu, -1);
  tcf_.clear();
  tcc_.clear();
  tfc_.clear();
  for (int col = 0; col < nu; ++col)
    for (SpMat::InnerIterator itj(J, col); itj; ++itj) {
      const int row = static_cast<int>(itj.row());
      const double v = itj.value();
      if (v == 0) continue;
      const bool rc = cidx[row] >= 0, cc = cidx[col] >= 0;
      if (rc && cc) tcc_.emplace_back(cidx[row], cidx[col], v);
      else if (rc && !cc) tcf_.emplace_back(cidx[row], col, v);
      else if (!rc && cc) {
        if (kpos[col] < 0) { kpos[col] = static_cast<int>(K_.size()); K_.push_back(col); }
        tfc_.emplace_back(row, kpos[col], v);
      }
    }
  // (the triplets come in J's storage order)
  set_from_ordered_triplets(JCF_, nc, nu, tcf_);
  set_from_ordered_triplets(JFC_, nu, static_cast<Eigen::Index>(K_.size()), tfc_);
  set_from_ordered_triplets(JCC_, nc, nc, tcc_);
  JCC_rows_ = JCC_;
}

// J_CC alone is the upwind Couette transport of theta through the cavity:
// each cell's row reads its own theta and its upstream neighbours', so unless
// the flow closes a loop inside the cavity it is triangular in an upwind
// order of the cells (found by Kahn's topological sort). Then the Schur
// complement S = J_CC - CW E' (E: the columns K) is solved by the Woodbury
// formula, with substitutions in that order and a dense |K| x |K| LU, instead
// of a sparse LU of S.
void JfoSchur::order_upwind() {
  const int nc = cav_.size;
  std::vector<int> pending(nc, 0);  // upstream cells not yet ordered
  bool diag = true;
  for (int r = 0; r < nc && diag; ++r) {
    bool has_diag = false;
    for (RowMat::InnerIterator itc(JCC_rows_, r); itc; ++itc) {
      if (itc.col() == r) has_diag = itc.value() != 0;
      else ++pending[r];
    }
    diag = has_diag;
  }
  cc_order_.clear();
  if (diag) {
    for (int r = 0; r < nc; ++r)
      if (pending[r] == 0) cc_order_.push_back(r);
    for (std::size_t q = 0; q < cc_order_.size(); ++q) {
      const int c = cc_order_[q];
      for (SpMat::InnerIterator itc(JCC_, c); itc; ++itc)
        if (itc.row() != c && --pending[itc.row()] == 0) cc_order_.push_back(static_cast<int>(itc.row()));
    }
  }
  cc_upwind_ = static_cast<int>(cc_order_.size()) == nc;
}

// CW = J_CF J_FF^-1 J_FC (nc x |K|; empty without columns K).
void JfoSchur::cavity_film_product(Eigen::MatrixXd& CW) {
  if (K_.empty()) return;
  if (chol_.modifiable()) {
    cavity_film_product_ldl(CW);
  } else {
    Eigen::MatrixXd W = chol_.solve(Eigen::MatrixXd(JFC_));
    for (int u : cav_.cells) W.row(u).setZero();
    CW = JCF_ * W;
  }
}

// On the simplicial LDL' factor (P J_FF P' = L D L'), by sparse
// substitutions: J_FC's columns have one or two entries, so the forward
// substitution touches only their reach, and J_CF reads only the film cells
// next to the cavity, so the backward one only computes those and the rows
// they depend on (the factor's upper part): a few times cheaper than full
// solves.
void JfoSchur::cavity_film_product_ldl(Eigen::MatrixXd& CW) {
  const int nu = nu_;
  cholmod_factor* F = chol_.factor();
  const LdlFactor L(F);
  ensure_pinv(F);
  need_.assign(nu, 0);
  for (const auto& t : tcf_) need_[pinv_[t.col()]] = 1;
  need_list_.clear();
  for (int j = 0; j < nu; ++j) {
    if (!need_[j]) continue;
    need_list_.push_back(j);
    for (int q = L.p[j] + 1; q < L.p[j] + L.nz[j]; ++q) need_[L.i[q]] = 1;
  }
  // Blocks of kCwBlock columns of J_FC at a time, the block's rows
  // contiguous (work: nu x kCwBlock, row-major), so that each factor entry
  // read serves the whole block.
  const int ncols = static_cast<int>(K_.size());
  CW.setZero(cav_.size, ncols);
  // (kept zero between uses: each block clears what it wrote)
  if (work_.size() != static_cast<Eigen::Index>(nu) * kCwBlock) work_.setZero(static_cast<Eigen::Index>(nu) * kCwBlock);
  if (touched_.size() != static_cast<std::size_t>(nu)) touched_.assign(nu, 0);
  for (int k0 = 0; k0 < ncols; k0 += kCwBlock) {
    const int nb = std::min(kCwBlock, ncols - k0);
    if (nb > 12) cavity_film_block<16>(k0, nb, CW);
    else if (nb > 8) cavity_film_block<12>(k0, nb, CW);
    else if (nb > 4) cavity_film_block<8>(k0, nb, CW);
    else cavity_film_block<4>(k0, nb, CW);
  }
}

// A block of nb <= Width columns of CW from k0 (Width: 16, or the multiple of
// 4 that fits the last columns).
template <int Width>
void JfoSchur::cavity_film_block(int k0, int nb, Eigen::MatrixXd& CW) {
  cholmod_factor* F = chol_.factor();
  const LdlFactor L(F);
  double* w = work_.data();
  std::vector<char>& touched = touched_;
  std::vector<int>& touched_list = touched_list_;
  int j0 = nu_;
  touched_list.clear();
  for (int k = 0; k < nb; ++k)
    for (SpMat::InnerIterator itb(JFC_, k0 + k); itb; ++itb) {
      const int j = pinv_[itb.row()];
      w[static_cast<std::size_t>(j) * Width + k] = itb.value();
      if (!touched[j]) { touched[j] = 1; touched_list.push_back(j); }
      j0 = std::min(j0, j);
    }
  forward_from_reach<Width>(F, j0, Width, w, touched, touched_list);  // L Z = P B
  for (auto jt = need_list_.rbegin(); jt != need_list_.rend(); ++jt) {  // L' W = D^-1 Z, needed rows
    const int j = *jt;
    double v[Width];
    const double* zj = w + static_cast<std::size_t>(j) * Width;
    const double dinv = 1 / L.x[L.p[j]];
    for (int k = 0; k < Width; ++k) v[k] = zj[k] * dinv;
    for (int q = L.p[j] + 1; q < L.p[j] + L.nz[j]; ++q) {
      const double* wi = w + static_cast<std::size_t>(L.i[q]) * Width;
      const double l = L.x[q];
      for (int k = 0; k < Width; ++k) v[k] -= l * wi[k];
    }
    std::copy(v, v + Width, w + static_cast<std::size_t>(j) * Width);
  }
  for (const auto& t : tcf_) {
    const double* wr = w + static_cast<std::size_t>(pinv_[t.col()]) * Width;
    for (int k = 0; k < nb; ++k) CW(t.row(), k0 + k) += t.value() * wr[k];
  }
  // clear the rows written: the forward substitution's reach and the
  // backward one's needed rows (a small part of work)
  for (int j : touched_list) {
    std::fill_n(w + static_cast<std::size_t>(j) * Width, Width, 0.0);
    touched[j] = 0;
  }
  for (int j : need_list_) std::fill_n(w + static_cast<std::size_t>(j) * Width, Width, 0.0);
}

// S^-1 = T^-1 + G M^-1 E' T^-1 with T = J_CC, G = T^-1 CW, M = I - E' G
void JfoSchur::prepare_woodbury(const Eigen::MatrixXd& CW) {
  wood_G_ = CW;
  cc_solve(wood_G_);
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(CW.cols(), CW.cols());
  for (int k = 0; k < static_cast<int>(K_.size()); ++k) M.row(k) -= wood_G_.row(cav_.index[K_[k]]);
  wood_lu_.compute(M);
  if (!wood_lu_.isInvertible()) cc_upwind_ = false;
}

// The sparse LU of S = J_CC - CW E'.
bool JfoSchur::factorize_schur_lu(const Eigen::MatrixXd& CW, std::string* message) {
  const int nc = cav_.size;
  for (std::size_t k = 0; k < K_.size(); ++k)
    for (int r = 0; r < nc; ++r)
      if (CW(r, k) != 0) tcc_.emplace_back(r, cav_.index[K_[k]], -CW(r, k));
  SpMat Sc(nc, nc);
  Sc.setFromTriplets(tcc_.begin(), tcc_.end());
  slu_.compute(Sc);
  if (slu_.info() != Eigen::Success) { *message = "JFO cavity Schur complement is singular"; return false; }
  return true;
}

// (the ordering is the pattern's, the same for every factorisation)
void JfoSchur::ensure_pinv(const cholmod_factor* F) {
  if (!pinv_.empty()) return;
  pinv_.resize(nu_);
  const int* perm = static_cast<const int*>(F->Perm);
  for (int k = 0; k < nu_; ++k) pinv_[perm[k]] = k;
}

void JfoSchur::solve(const Eigen::VectorXd& b, Eigen::VectorXd& out) { kept_solve(b, out); }
void JfoSchur::solve(const Eigen::MatrixXd& b, Eigen::MatrixXd& out) { kept_solve(b, out); }

// J out = b with the kept factorisations of the current cavity set (b a
// vector, or a matrix of right-hand sides solved together)
template <class Mat>
void JfoSchur::kept_solve(const Mat& b, Mat& out) {
  const Eigen::Index m = b.cols();
  const int nc = cav_.size;
  if (kept_ == Kept::Lu) { out = lu_.solve(b); return; }
  if (kept_ == Kept::Schur && !K_.empty() && chol_.modifiable()) {
    if (m == 1) schur_solve_ldl<1>(b, out);  // a Newton step
    else if (m == 6) schur_solve_ldl<6>(b, out);  // the responses to three squeeze and three gap modes
    else schur_solve_ldl<0>(b, out);
    return;
  }
  Mat rF = b;
  for (int u : cav_.cells) rF.row(u).setZero();
  const Mat y = chol_.solve(rF);
  if (kept_ == Kept::Full) { out = y; return; }
  Mat rc(nc, m);
  for (int k = 0; k < nc; ++k) rc.row(k) = b.row(cav_.cells[k]);
  rc -= JCF_ * y;
  const Mat dC = schur_cavity_solve(rc);
  if (!K_.empty()) {  // the full-film part: J_FF dF = r_F - J_FC dC
    Mat dK(static_cast<Eigen::Index>(K_.size()), m);
    for (std::size_t k = 0; k < K_.size(); ++k) dK.row(static_cast<Eigen::Index>(k)) = dC.row(cav_.index[K_[k]]);
    rF -= JFC_ * dK;
    out = chol_.solve(rF);
  } else {
    out = y;
  }
  for (int k = 0; k < nc; ++k) out.row(cav_.cells[k]) = dC.row(k);
}

// The Schur solve on the simplicial LDL' factor itself (P J_FF P' = L D L'),
// with one full solve instead of two: z = D^-1 L^-1 P r_F once; J_CF y needs
// y only at the film cells next to the cavity, which a partial backward
// substitution (the needed rows of the Schur products) gives; and the
// full-film part J_FF^-1 (r_F - J_FC d_K) is the backward substitution of z
// less D^-1 L^-1 P J_FC d_K, a forward substitution from J_FC's few rows
// (their reach only). Width: the columns (1 or 6), or 0 for b.cols().
template <int Width, class B, class Out>
void JfoSchur::schur_solve_ldl(const B& b, Out& out) {
  const std::vector<int>& cidx = cav_.index;
  const int nu = nu_, nc = cav_.size;
  const int m = Width > 0 ? Width : static_cast<int>(b.cols());
  cholmod_factor* F = chol_.factor();
  const LdlFactor L(F);
  const std::size_t len = static_cast<std::size_t>(nu) * m;
  ldl_z_.assign(len, 0.0);
  if (ldl_v_.size() < len) ldl_v_.resize(len);
  if (ldl_s_.size() < len) ldl_s_.assign(len, 0.0);
  double* z = ldl_z_.data();
  for (int u = 0; u < nu; ++u)
    if (cidx[u] < 0)
      for (int k = 0; k < m; ++k) z[static_cast<std::size_t>(pinv_[u]) * m + k] = b(u, k);
  ldl_forward_all<Width>(L, nu, m, z);
  // y = J_FF^-1 r_F on the needed rows: L' v = z there
  double* v = ldl_v_.data();
  ldl_backward_rows<Width>(L, need_list_, m, z, v);
  // r_C - J_CF y
  Eigen::MatrixXd rc(nc, m);
  for (int k = 0; k < nc; ++k)
    for (int c = 0; c < m; ++c) rc(k, c) = b(cav_.cells[k], c);
  for (int col = 0; col < JCF_.outerSize(); ++col)
    for (SpMat::InnerIterator itc(JCF_, col); itc; ++itc) {
      const double* vr = v + static_cast<std::size_t>(pinv_[col]) * m;
      for (int c = 0; c < m; ++c) rc(itc.row(), c) -= itc.value() * vr[c];
    }
  const Eigen::MatrixXd dC = schur_cavity_solve(rc);
  // z -= D^-1 L^-1 P J_FC d_K, from J_FC's rows through their reach
  double* sv = ldl_s_.data();
  if (touched_.size() != static_cast<std::size_t>(nu)) touched_.assign(nu, 0);
  int j0 = nu;
  touched_list_.clear();
  for (std::size_t k = 0; k < K_.size(); ++k)
    for (SpMat::InnerIterator itb(JFC_, static_cast<Eigen::Index>(k)); itb; ++itb) {
      const int j = pinv_[itb.row()];
      const int r = cidx[K_[k]];
      for (int c = 0; c < m; ++c) sv[static_cast<std::size_t>(j) * m + c] += itb.value() * dC(r, c);
      if (!touched_[j]) { touched_[j] = 1; touched_list_.push_back(j); }
      j0 = std::min(j0, j);
    }
  forward_from_reach<Width>(F, j0, m, sv, touched_, touched_list_);
  for (int j : touched_list_) {
    const double d = L.x[L.p[j]];
    double* sj = sv + static_cast<std::size_t>(j) * m;
    double* zj = z + static_cast<std::size_t>(j) * m;
    for (int k = 0; k < m; ++k) { zj[k] -= sj[k] / d; sj[k] = 0; }
    touched_[j] = 0;
  }
  ldl_backward_all<Width>(L, nu, m, z);
  out.resize(nu, m);
  for (int u = 0; u < nu; ++u) {
    if (cidx[u] >= 0) {
      for (int c = 0; c < m; ++c) out(u, c) = dC(cidx[u], c);
    } else {
      const double* xs = z + static_cast<std::size_t>(pinv_[u]) * m;
      for (int c = 0; c < m; ++c) out(u, c) = xs[c];
    }
  }
}

// The cavity part of a Schur step: d_C = S^-1 rc, S = J_CC - J_CF J_FF^-1
// J_FC (by the Woodbury formula where J_CC is upwind-triangular, else by the
// sparse LU of S); rc is overwritten.
template <class Mat>
Mat JfoSchur::schur_cavity_solve(Mat& rc) {
  if (!cc_upwind_) return Mat(slu_.solve(rc));
  cc_solve(rc);
  Mat dC = rc;
  if (!K_.empty()) {
    Mat ez(static_cast<Eigen::Index>(K_.size()), rc.cols());
    for (std::size_t k = 0; k < K_.size(); ++k) ez.row(static_cast<Eigen::Index>(k)) = rc.row(cav_.index[K_[k]]);
    dC += wood_G_ * wood_lu_.solve(ez);
  }
  return dC;
}

// b = J_CC^-1 b, by substitution in cc_order
template <class B>
void JfoSchur::cc_solve(B& b) {
  for (int r : cc_order_) {
    double d = 1;
    for (RowMat::InnerIterator itc(JCC_rows_, r); itc; ++itc) {
      if (itc.col() == r) { d = itc.value(); continue; }
      for (int j = 0; j < b.cols(); ++j) b(r, j) -= itc.value() * b(itc.col(), j);
    }
    for (int j = 0; j < b.cols(); ++j) b(r, j) /= d;
  }
}

}  // namespace egm::cavitation
