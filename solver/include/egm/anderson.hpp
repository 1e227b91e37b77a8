#pragma once
// Anderson acceleration of a fixed point: the EHD coupling's u <- K p(u)
// (docs/model.md §9, §11 "As solved"), in the fixed-gap evaluation and the march.
#include <vector>

#include <Eigen/Dense>

namespace egm {

// Anderson acceleration (Walker & Ni 2011; the IQN-ILS of partitioned
// fluid-structure coupling) of an EHD fixed point u <- D(p(u)): from the last
// `depth` iterates x_i and residuals f_i = D(p(x_i)) - x_i, the next iterate
// is x + b f - (dX + b dF) gamma, gamma the least-squares solution of
// dF gamma ~ f (b the relaxation: the plain relaxed update while there is no
// history). A history whose residual differences are (nearly) collinear is
// dropped and started again from the current iterate; an update more than
// max_extrapolation times the residual's max norm from x is not trusted (the
// relaxed one is taken). The map must be a function of u alone.
class AndersonAccelerator {
 public:
  AndersonAccelerator(int depth, double relaxation, double max_extrapolation)
      : depth_(depth), b_(relaxation), max_extrapolation_(max_extrapolation) {}
  // The next iterate from the current one x and its residual f (same size; a
  // change of size restarts the history).
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& f);
  void reset() { x_.clear(), f_.clear(); }

 private:
  int depth_;
  double b_, max_extrapolation_;
  std::vector<Eigen::VectorXd> x_, f_;  // oldest first
};

}  // namespace egm
