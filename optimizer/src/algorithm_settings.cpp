#include "egmopt/algorithm_settings.hpp"

namespace egmopt {

namespace {

bool fail(std::string* error, const std::string& reason) {
  if (error) *error = reason;
  return false;
}

}  // namespace

bool DmsSettings::IsValid(std::string* error) const {
  if (!(initial_step > 0 && initial_step <= 1)) return fail(error, "initial_step must be in (0, 1]");
  if (!(min_step > 0 && min_step < initial_step)) return fail(error, "min_step must be in (0, initial_step)");
  if (initial_points < 0) return fail(error, "initial_points must be >= 0");
  if (poll_centres < 1) return fail(error, "poll_centres must be >= 1");
  return true;
}

bool NloptSettings::IsValid(std::string* error) const {
  if (!egm::from_name(kScalarizations, scalarization))
    return fail(error, "unknown scalarization \"" + scalarization +
                           "\". Valid scalarizations are: " + egm::joined_names(kScalarizations));
  if (!egm::from_name(kLocalMethods, local_method))
    return fail(error, "unknown local_method \"" + local_method + "\". Valid methods are: " + egm::joined_names(kLocalMethods));
  if (weights < 1) return fail(error, "weights must be >= 1 (got " + std::to_string(weights) + ")");
  if (max_iterations < 1) return fail(error, "max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")");
  return true;
}

bool IpoptSettings::IsValid(std::string* error) const {
  if (epsilon_levels < 1) return fail(error, "epsilon_levels must be >= 1 (got " + std::to_string(epsilon_levels) + ")");
  if (!(fd_step > 0 && fd_step <= 0.5)) return fail(error, "fd_step must be in (0, 0.5] (got " + std::to_string(fd_step) + ")");
  if (max_iterations < 1) return fail(error, "max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")");
  return true;
}

}  // namespace egmopt
