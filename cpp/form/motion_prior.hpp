#pragma once
// Sec. III-B initialization: constant velocity from the previous two poses. The motion
// is scaled by the ratio of the time steps, so a dropped scan or an irregular rate keeps
// the prediction right.
#include "form/lie.hpp"

namespace form {

struct StampedPose {
  double stamp = 0.0;
  Pose pose = Pose::Identity();
};

// prev2 is older than prev1; predicts the pose at `stamp`.
Pose predict_constant_velocity(const StampedPose& prev2, const StampedPose& prev1, double stamp);

}  // namespace form
