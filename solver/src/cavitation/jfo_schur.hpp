#pragma once
// The linear algebra of the JFO Newton iteration (docs/model.md §5): each
// Newton system J d = b solved by a Schur complement on the cavity cells.
//
// The full-film block J_FF is the (SPD) Poiseuille matrix restricted to the
// full-film cells, factorised by CHOLMOD on a fixed pattern (cavity rows
// become identity rows); the cavity block is small and solved by sparse LU.
// J_FC has columns only at cavity cells upstream of the film (reformation).
// J_FF depends on the cavity set only (the matrix depends on h alone): while
// the set holds, its factorisation and the Schur complement of the last
// change are kept (a chord step; only the lagged density moves them).
#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>
#include <memory>
#include <string>
#include <vector>

#include "cavitation/jfo_pattern.hpp"
#include "egm/film.hpp"
#include "film/discretization.hpp"

namespace egm::cavitation {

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

// The cavity set of a Newton iterate: the unknowns with phi < 0.
struct CavitySet {
  std::vector<int> index;  // per unknown: its place among the cavity cells, -1 in the full film
  std::vector<int> cells;  // the cavity cells (unknowns), ascending
  int size = 0;
};

// The kept factorisations of the Newton system at one cavity set: classify()
// an iterate, factorize() the Jacobian when its cavity set is new, then
// solve() as often as needed.
class JfoSchur {
 public:
  // The Jacobian J (values) and the full-film block L (pattern) live in `pattern`.
  JfoSchur(const film::Discretization& D, JfoPattern& pattern, const FilmOptions& o);

  // The cavity set of phi; true if it is not the one factorised (or none is).
  bool classify(const Eigen::VectorXd& phi);
  const CavitySet& cavity() const { return cav_; }
  // Factorise the Jacobian (pattern.J, assembled at the current cavity set);
  // false with *message on failure.
  bool factorize(std::string* message);
  // out = J^-1 b with the kept factorisations (b one right-hand side, or a
  // matrix of them solved together).
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& out);
  void solve(const Eigen::MatrixXd& b, Eigen::MatrixXd& out);
  // Factorisations updated row by row instead of recomputed.
  int row_updates() const { return row_updates_; }

 private:
  // J_FF's factorisation at the new cavity set: row updates or afresh.
  bool update_full_film_block(std::string* message);
  bool update_rows(std::string* message);
  bool refactorize(std::string* message);
  int count_feeding_columns() const;
  bool factorize_lu(std::string* message);
  void build_blocks();
  void order_upwind();
  void cavity_film_product(Eigen::MatrixXd& CW);
  void cavity_film_product_ldl(Eigen::MatrixXd& CW);
  template <int Width>
  void cavity_film_block(int k0, int nb, Eigen::MatrixXd& CW);
  void prepare_woodbury(const Eigen::MatrixXd& CW);
  bool factorize_schur_lu(const Eigen::MatrixXd& CW, std::string* message);
  void ensure_pinv(const cholmod_factor* F);

  template <class Mat>
  void kept_solve(const Mat& b, Mat& out);
  template <int Width, class B, class Out>
  void schur_solve_ldl(const B& b, Out& out);
  template <class Mat>
  Mat schur_cavity_solve(Mat& rc);
  template <class B>
  void cc_solve(B& b);

  using RowMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  struct FreeSparse {
    cholmod_common* common;
    void operator()(cholmod_sparse* m) const { cholmod_free_sparse(&m, common); }
  };
  // Beyond this many cavity columns feeding the full film (and half the
  // cavity), one sparse LU of the whole Jacobian is cheaper than the Schur
  // complement.
  static constexpr int kMaxSchurColumns = 400;
  static constexpr int kCwBlock = 16;  // (the cavity_film_block widths assume 16)

  const film::Discretization& D_;
  JfoPattern& pattern_;
  const FilmOptions& o_;
  const int nu_;
  std::vector<double> diag_a_;            // the Poiseuille matrix's diagonal
  const std::shared_ptr<JfoCholmod> cached_;
  ModifiableCholmod& chol_;
  Eigen::UmfPackLU<SpMat> lu_;
  bool lu_analysed_ = false;
  // the kept factorisations of the last cavity set
  enum class Kept { None, Full, Lu, Schur } kept_ = Kept::None;
  CavitySet cav_;
  std::vector<int> prev_index_;           // the cavity set factorised
  int row_updates_ = 0;
  std::vector<int> K_;                    // cavity columns that feed full-film rows
  std::vector<Eigen::Triplet<double>> tcf_, tcc_, tfc_;  // J_CF, J_CC, J_FC (columns K) in J's storage order
  SpMat JCF_, JFC_;                       // J_CF, and J_FC's columns K
  std::vector<char> need_;                // Schur products: rows of the factor needed
  std::vector<int> need_list_;
  Eigen::VectorXd work_;
  std::vector<char> touched_;             // rows of work the forward substitution has reached
  std::vector<int> touched_list_;         // (those rows)
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> slu_;
  SpMat JCC_;                             // J_CC, by columns and by rows
  RowMat JCC_rows_;
  std::vector<int> cc_order_;             // an upwind order of the cavity cells
  bool cc_upwind_ = false;                // J_CC is triangular in cc_order: the Woodbury solve
  Eigen::MatrixXd wood_G_;
  Eigen::FullPivLU<Eigen::MatrixXd> wood_lu_;
  // for the row updates: the factor's inverse permutation, one n-by-1 column
  std::vector<int> pinv_;
  std::unique_ptr<cholmod_sparse, FreeSparse> rcol_;
  std::vector<double> ldl_z_, ldl_v_, ldl_s_;  // nu x m, row-major (ldl_s kept zero between uses)
};

}  // namespace egm::cavitation
