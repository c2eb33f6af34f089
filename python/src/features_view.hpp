#pragma once
// form.Features: the keypoints of a scan plus its grid size (to turn indices into rows/cols).
#include "form/features.hpp"

namespace form::py {
struct FeaturesView {
  Features features;
  int rows = 0, cols = 0;
};
}  // namespace form::py
