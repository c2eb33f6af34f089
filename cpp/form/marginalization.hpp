#pragma once
// Sec. III-C: scans leaving the window are marginalized. The factors touching them and
// the current prior are linearized at the current estimate and the leaving poses are
// eliminated by Schur complement, leaving one dense linear prior on the poses they touched.
#include <vector>

#include "form/smoother.hpp"

namespace form {

// `terms` holds the factors touching `remove` and the current prior. Returns the new
// prior, which replaces the old one (its information is folded in).
LinearTerm marginalize(const Window& window, const Terms& terms, const std::vector<int>& remove);

}  // namespace form
