#pragma once
// Internal finite-element layer behind egm/structure.hpp: an extruded,
// body-fitted hexahedral mesh of a 2D footprint, 8-node hexahedra with
// incompatible modes, sparse assembly on the free DOFs, CHOLMOD Cholesky and
// parallel multi-RHS solves. The verification tests and the benchmark use it
// directly (tests/structure_test.cpp, bench/structure_bench.cpp).
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/structure.hpp"
#include "egm/types.hpp"

namespace egm::fe {

// ---------------------------------------------------------------- geometry
// A plane region: inside every polygon listed as `outer` (intersection, even-odd
// within each), outside every `hole` polygon and every hole circle.
struct Circle { Vec2 c; double r = 0; };
struct Footprint {
  std::vector<Polygon> outer;
  std::vector<Polygon> holes;
  std::vector<Circle> hole_circles;
  bool contains(Vec2 p) const;
  // Closest point on the region's boundary (any polygon edge or circle).
  Vec2 closest_boundary_point(Vec2 p) const;
  double boundary_distance(Vec2 p) const;
  // Convex corners of the region (polygon vertices turning by more than
  // `min_turn_rad` with the material inside the angle): the buffer layer puts
  // a node on each. Reflex corners need none (closest points reach them).
  std::vector<Vec2> convex_corners(double min_turn_rad = 0.5) const;
};

// Uniform grid lines with spacing h covering [lo, hi], aligned to multiples of
// `align` (> 0) measured from 0: first line <= lo, last >= hi.
std::vector<double> aligned_lines(double lo, double hi, double h, double align);
// Layer interfaces 0 = z0 < z1 < ... < zn = t: n layers, successive thicknesses
// growing by `growth` (1 = uniform) from z = 0.
std::vector<double> graded_layers(double t, int n, double growth);

// ------------------------------------------------------------------- mesh
// A footprint meshed on a tensor grid (xs x ys), extruded through zs (layer k
// between zs[k] and zs[k+1]; z = zs.front() is the "face", zs.back() the
// "back"). With boundary fitting (the default) the grid cells lying inside
// the footprint by at least 0.3 cell widths form a staircase core, and one
// layer of quadrilaterals joins the core's boundary nodes to their closest
// points on the true boundary (the "buffer layer" of grid-based meshers,
// e.g. Schneiders 1996), sharp convex corners getting a node; without it,
// the cells whose centre is inside (a staircase, for comparison).
struct ExtrudedMesh {
  std::vector<double> xs, ys, zs;
  int nx = 0, ny = 0;                    // cells per direction of the grid
  std::vector<int> cell_of_slot;         // nx*ny grid slot -> core cell id or -1
  std::vector<std::array<int, 2>> cell_ij;      // grid slot of a core cell; {-1, -1} for buffer cells
  std::vector<std::array<int, 4>> cell_nodes;   // plane node ids, counter-clockwise
  std::vector<Vec2> plane_xy;            // plane node positions
  std::vector<char> plane_on_boundary;   // plane node on the mesh boundary
  std::vector<int> cell_colour;          // cells of one colour share no node
  std::vector<int> layer_material;       // per layer: material id
  int core_cells = 0, buffer_cells = 0, dropped_buffer_cells = 0;

  int layers() const { return static_cast<int>(zs.size()) - 1; }
  int plane_nodes() const { return static_cast<int>(plane_xy.size()); }
  int cells() const { return static_cast<int>(cell_nodes.size()); }
  int nodes() const { return plane_nodes() * (layers() + 1); }
  int elements() const { return cells() * layers(); }
  int node(int plane_node, int k) const { return plane_node * (layers() + 1) + k; }
  bool is_box(int c) const { return cell_ij[c][0] >= 0; }
  Eigen::Vector3d position(int node_id) const;
  // 8 node ids of element (cell c, layer k): bottom (z_k) ccw, then top.
  std::array<int, 8> element_nodes(int c, int k) const;
  double cell_area(int c) const;
  Vec2 cell_centroid(int c) const;
};

ExtrudedMesh build_extruded_mesh(const Footprint& fp, std::vector<double> xs, std::vector<double> ys,
                                 std::vector<double> zs, std::vector<int> layer_material,
                                 bool fit_boundary = true);

// --------------------------------------------------------------- elements
struct IsoMaterial { double E = 0, nu = 0, alpha = 0; };  // alpha: linear thermal expansion (1/K)
enum class ElementKind {
  Trilinear,          // standard 8-node hexahedron, 2x2x2 Gauss (locks in bending)
  IncompatibleModes,  // Wilson-Taylor: + 9 internal modes (1 - xi^2 ...), Taylor's J0 correction, condensed
};
// 24 x 24 stiffness of a hexahedron with nodes x (ordered as element_nodes).
Eigen::Matrix<double, 24, 24> hex_stiffness(const std::array<Eigen::Vector3d, 8>& x, const IsoMaterial& m,
                                            ElementKind kind);
// 24 equivalent nodal forces of a free thermal strain alpha dT (1, 1, 1, 0, 0, 0),
// dT (K) given at the 8 nodes and interpolated trilinearly; K u = f gives the
// thermal displacement.
Eigen::Matrix<double, 24, 1> hex_thermal_load(const std::array<Eigen::Vector3d, 8>& x, const IsoMaterial& m,
                                              const std::array<double, 8>& dT, ElementKind kind);

// ------------------------------------------------------------- assembly
// DOF d = 3 * node + component. prescribed[d] = NaN: free; else its value.
struct DofMap {
  std::vector<int> free_index;  // 3 * nodes: free id or -1
  int free = 0;
};
DofMap make_dof_map(const std::vector<double>& prescribed);

struct Assembly {
  Eigen::SparseMatrix<double> K;   // free x free, lower triangle (column major)
  Eigen::VectorXd lift;            // -K_fp u_p (non-zero prescribed values), size free
  double time_s = 0;
};
Assembly assemble(const ExtrudedMesh& mesh, const std::vector<IsoMaterial>& materials, ElementKind kind,
                  const DofMap& dofs, const std::vector<double>& prescribed, int threads = 0);

// Consistent nodal weights of a face cell: integral of N_a over the cell's
// (planar, bilinear) quad, a = 0..3 in cell_nodes order.
std::array<double, 4> cell_load_weights(const ExtrudedMesh& m, int c);
// Consistent z-loads (on all DOFs, size 3 * nodes) for a pressure field p(x, y)
// on the face (pushing +z, sign = +1) or the back (pushing -z, sign = -1),
// integrated with q x q Gauss points on each of sub x sub parts of a cell
// (sub > 1 for discontinuous fields).
Eigen::VectorXd pressure_load(const ExtrudedMesh& m, bool on_back, const std::function<double(Vec2)>& p,
                              int q = 4, int sub = 1);

// ---------------------------------------------------------------- solver
// Sparse Cholesky by CHOLMOD (supernodal, AMD/METIS ordering chosen by
// CHOLMOD), factorized once; solves for blocks of right-hand sides, in
// parallel over blocks with TBB (one cholmod_common per task).
class Cholesky {
 public:
  Cholesky();
  ~Cholesky();
  Cholesky(const Cholesky&) = delete;
  Cholesky& operator=(const Cholesky&) = delete;
  bool factorize(const Eigen::SparseMatrix<double>& lower, std::string* error);
  // Solve A X = B in place (B: n x m, column major). Thread-safe.
  // SolveKernel::Cholmod: cholmod_solve (its supernodal kernels run on the
  // system BLAS, the reference BLAS here). SolveKernel::Eigen: the same
  // supernodal forward/back substitution on CHOLMOD's factor, with Eigen's
  // dense triangular-solve and GEMM kernels on each supernode.
  enum class SolveKernel { Cholmod, Eigen };
  // Work arrays of the Eigen kernel, reusable across calls of one thread (a
  // fresh multi-MB array per call goes through mmap and page faults, which
  // serialize the threads).
  struct Workspace {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> X, T;
  };
  bool solve(Eigen::MatrixXd& B, SolveKernel kernel = SolveKernel::Eigen, Workspace* ws = nullptr) const;
  double factor_nonzeros() const;
  double factor_flops() const;
  int n() const { return n_; }
 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
};

// Solve for many right-hand sides given as the columns of a sparse matrix,
// in blocks of `block` columns spread over `threads` TBB workers (0 = TBB
// default); `consume(first_column, X_block)` receives each solved block
// (called concurrently from several threads for different blocks).
void solve_columns(const Cholesky& chol, const Eigen::SparseMatrix<double>& rhs, int block, int threads,
                   const std::function<void(int, const Eigen::MatrixXd&)>& consume,
                   Cholesky::SolveKernel kernel = Cholesky::SolveKernel::Eigen);

// ------------------------------------------------------- panel models
// A solid ready for influence matrices: mesh, materials, supports, panels and
// the consistent loads of unit pressure on each panel (columns of F_*, on the
// free DOFs; face loads push +z, back loads -z).
struct PanelModel {
  std::string kind;                 // "bushing" | "gear"
  ExtrudedMesh mesh;
  std::vector<IsoMaterial> materials;
  std::vector<double> prescribed;   // per DOF: NaN free, else 0
  DofMap dofs;
  PanelGrid face, back;             // back has no panels for a gear
  std::vector<int> face_cell_panel, back_cell_panel;  // per cell: panel id or -1
  Eigen::SparseMatrix<double> F_face, F_back;
  // Thermal loads (columns per face panel, on the free DOFs): a temperature
  // rise of 1 K over the panel's footprint at the face, falling linearly to 0
  // at depth thermal_depth_m (and 0 beyond), as free thermal strain.
  double thermal_depth_m = 0;
  Eigen::SparseMatrix<double> F_thermal;
  // Face panel averages of the normal displacement: (1/A_i) F_face_i^T u.
  Eigen::VectorXd face_panel_average(const Eigen::VectorXd& u_free) const;
  // Free-DOF vector of a full (3 * nodes) one.
  Eigen::VectorXd restrict_to_free(const Eigen::VectorXd& full) const;
  int face_node_z_dof(int plane_node) const;  // free id of u_z at (plane node, face), or -1
};
// Build the models of docs/model.md §9 (throw std::invalid_argument on bad input).
PanelModel bushing_model(const Design& d, const StructureOptions& o);
PanelModel gear_model(const Design& d, const StructureOptions& o);

// Assemble, factorize once, and fill K_face (and K_back) by blocked,
// parallel solves: K_face = A_f^-1 F_f^T X, K_back = A_f^-1 X^T F_b with
// X = K^-1 F_f (so the back columns need no solves of their own), and
// K_thermal = A_f^-1 X^T F_thermal likewise (K symmetric).
struct InfluenceMatrices {
  Eigen::MatrixXd K_face, K_back, K_thermal;
  StructureSummary summary;
};
InfluenceMatrices compute_influence(const PanelModel& m, const StructureOptions& o,
                                    ElementKind kind = ElementKind::IncompatibleModes);

// Peak resident set size of this process so far (MB), from getrusage.
double peak_rss_mb();

}  // namespace egm::fe
