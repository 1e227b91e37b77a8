#pragma once
// The settings of the optimization algorithms: each algorithm's own struct,
// checked by its IsValid, side by side in AlgorithmSettings, which names the
// algorithm to run. The name tables (egm/names.hpp) feed both the study
// reader's choices and the algorithms' parsing of the names.
#include <array>
#include <cstdint>
#include <string>

#include "egm/names.hpp"

namespace egmopt {

enum class AlgorithmKind { Dms, Nlopt, Ipopt };
inline constexpr std::array<egm::Named<AlgorithmKind>, 3> kAlgorithms{
    {{"dms", AlgorithmKind::Dms}, {"nlopt", AlgorithmKind::Nlopt}, {"ipopt", AlgorithmKind::Ipopt}}};

// "dms": Direct MultiSearch (Custodio et al. 2011).
struct DmsSettings {
  double initial_step = 0.25;       // in normalised coordinates
  double min_step = 1.0 / 64;       // stop polling a point below this step
  int initial_points = 0;           // extra Latin-hypercube starting points (0 = 2n)
  int poll_centres = 2;             // centres polled per iteration (parallel work)
  // false with the reason in *error (if error), e.g. "poll_centres must be >= 1".
  bool IsValid(std::string* error) const;
};

// "nlopt": NLopt on scalarizations of the objectives.
enum class Scalarization { WeightedSum, Chebyshev };
inline constexpr std::array<egm::Named<Scalarization>, 2> kScalarizations{
    {{"weighted_sum", Scalarization::WeightedSum}, {"chebyshev", Scalarization::Chebyshev}}};
enum class LocalMethod { Bobyqa, Cobyla, NelderMead, Direct };  // Direct: the global DIRECT-L
inline constexpr std::array<egm::Named<LocalMethod>, 4> kLocalMethods{{{"bobyqa", LocalMethod::Bobyqa},
                                                                       {"cobyla", LocalMethod::Cobyla},
                                                                       {"neldermead", LocalMethod::NelderMead},
                                                                       {"direct", LocalMethod::Direct}}};
struct NloptSettings {
  std::string scalarization = "chebyshev";   // a name of kScalarizations
  std::string local_method = "bobyqa";       // a name of kLocalMethods ("direct": global)
  int weights = 5;                  // number of weight vectors
  int max_iterations = 30;          // per scalarized sub-problem
  // false with the reason in *error (if error), e.g. "weights must be >= 1 (got 0)".
  bool IsValid(std::string* error) const;
};

// "ipopt": Ipopt on epsilon-constraint sub-problems.
struct IpoptSettings {
  int epsilon_levels = 5;
  double fd_step = 0.02;            // forward-difference step, normalised coordinates
  int max_iterations = 30;          // per sub-problem
  // false with the reason in *error (if error), e.g. "fd_step must be in (0, 0.5] (got 0.6)".
  bool IsValid(std::string* error) const;
};

// The algorithm to run (name) and its settings; the other algorithms' keep
// their defaults.
struct AlgorithmSettings {
  std::string name = "dms";         // a name of kAlgorithms
  std::uint64_t seed = 1;
  DmsSettings dms;
  NloptSettings nlopt;
  IpoptSettings ipopt;
};

}  // namespace egmopt
