#pragma once
// Types shared by the bushing's balance (balance/) and the march (march/),
// docs/model.md §11-§12. The state is N = 3 (h0, h1, h2 of the bushing: a
// symmetric machine) or N = 4 (and h_B, the asymmetric machine's uniform gap
// on the solid bearing's side); each step of the period carries fields on
// each deformable face: gap A's drive and driven gear faces, then (N = 4)
// gap B's.
#include <Eigen/Dense>
#include <array>
#include <vector>

namespace egm::march {

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;
template <int N>
using MatN = Eigen::Matrix<double, N, N>;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// The machine's lateral gaps: gap A and, N = 4, gap B.
template <int N>
inline constexpr int kGaps = N == 4 ? 2 : 1;
// The faces that deform and carry temperatures: two gears per gap.
template <int N>
inline constexpr int kFaces = 2 * kGaps<N>;
// One per-cell field per face, on that gear's grid.
template <int N>
using FaceFields = std::array<std::vector<double>, kFaces<N>>;

}  // namespace egm::march
