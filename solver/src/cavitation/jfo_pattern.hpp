#pragma once
// The sparsity pattern of the JFO Newton system (docs/model.md §5).
#include <Eigen/Sparse>
#include <array>
#include <utility>
#include <vector>

namespace egm::cavitation {

using SpMat = Eigen::SparseMatrix<double>;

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
  JfoPattern(const std::vector<std::pair<int, int>>& faces, int nu);
};

}  // namespace egm::cavitation
