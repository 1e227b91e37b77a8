#pragma once
// The quasi-static settling before the march (docs/model.md §12): the
// period-averaged equilibrium (rates zero) on a quarter of the steps, by
// pseudo-transient continuation, with the thermal model's quasi-static
// temperatures in between, and then every step handed its temperatures and
// deformation from the settled ones.
#include "march/march.hpp"

namespace egm::march {

// Settles h; false if the bushing lifts off (res then says so: status and
// message). res.metrics gets the thermal rounds' counts and changes.
template <int N>
bool settle(March<N>& M, VecN<N>& h, Result& res);

}  // namespace egm::march
