// `egmopt sweep STUDY`: reads the study (sweep_reader.cpp) and its design,
// and runs the study's kind (sweep_runs.hpp).
#include "egmopt/sweep.hpp"

#include "egm/design_io.hpp"
#include "sweep_runs.hpp"

namespace egmopt {

int run_sweep(const SweepArgs& a, std::ostream& out) {
  const SweepStudy st = read_sweep_study(a.study);
  const egm::Design base = egm::load_design(st.design_path);
  if (st.kind != "load_support") egm::require_balance(base);  // (fixed gaps need none)
  switch (egm::from_name(kSweepKinds, st.kind).value_or(SweepKind::LoadSupport)) {
    case SweepKind::OperatingPoints: return run_operating_points(st, base, a, out);
    case SweepKind::Sequence: return run_sequence(st, base, a, out);
    case SweepKind::LoadSupport: break;
  }
  return run_load_support(st, base, a, out);
}

}  // namespace egmopt
