#pragma once
// The printed reports of `egmopt evaluate`: of a fixed-gap evaluation (a gap,
// and for an asymmetric machine gap B and the machine of both) and of a full
// evaluation (the march to the periodic state).
#include <ostream>

#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egmopt/commands.hpp"

namespace egmopt {

// One fixed-gap evaluation at the bushing state s (gap_b: the solid bearing's
// films, s uniform).
void print_fixed_gap(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                     const egm::FixedGapOptions& opt, const egm::BushingState& s, const egm::FixedGapResult& r,
                     bool gap_b, std::ostream& out);
// An asymmetric machine's gaps A (r) and B (rb) together: the machine's
// totals and the gears' axial balance.
void print_machine_of_both_gaps(const egm::FixedGapResult& r, const egm::FixedGapResult& rb, std::ostream& out);
// A full evaluation; of a failed one only its status and where its outputs say why.
void print_full_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                           const egm::ModelOptions& o, const egm::Result& r, std::ostream& out);

}  // namespace egmopt
