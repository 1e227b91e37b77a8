// Anderson acceleration (egm/anderson.hpp).
#include "egm/anderson.hpp"

#include <Eigen/QR>

namespace egm {

Eigen::VectorXd AndersonAccelerator::next(const Eigen::VectorXd& x, const Eigen::VectorXd& f) {
  if (!x_.empty() && x_.back().size() != x.size()) reset();
  Eigen::VectorXd out = x + b_ * f;
  const int m = static_cast<int>(x_.size());
  if (m > 0) {
    Eigen::MatrixXd dX(x.size(), m), dF(x.size(), m);
    for (int i = 0; i < m; ++i) {  // differences of consecutive iterates, the current one last
      const auto q = static_cast<std::size_t>(i);
      const Eigen::VectorXd& x1 = i + 1 < m ? x_[q + 1] : x;
      const Eigen::VectorXd& f1 = i + 1 < m ? f_[q + 1] : f;
      dX.col(i) = x1 - x_[q];
      dF.col(i) = f1 - f_[q];
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
    qr.setThreshold(1e-8);  // nearly collinear residual differences count as dependent
    qr.compute(dF);
    if (qr.rank() == m) {
      const Eigen::VectorXd accelerated = out - (dX + b_ * dF) * qr.solve(f);
      if ((accelerated - x).lpNorm<Eigen::Infinity>() <= max_extrapolation_ * f.lpNorm<Eigen::Infinity>())
        out = accelerated;
    } else {
      reset();  // a degenerate history: start it again from this iterate
    }
  }
  x_.push_back(x);
  f_.push_back(f);
  if (static_cast<int>(x_.size()) > depth_) {
    x_.erase(x_.begin());
    f_.erase(f_.begin());
  }
  return out;
}

}  // namespace egm
