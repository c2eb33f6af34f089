#include "form/motion_prior.hpp"

namespace form {

Pose predict_constant_velocity(const StampedPose& prev2, const StampedPose& prev1, double stamp) {
  const double dt_prev = prev1.stamp - prev2.stamp;
  const double dt_next = stamp - prev1.stamp;
  // Without usable stamps, fall back to one step per scan (the authors' rule).
  const double scale = (dt_prev > 1e-9 && dt_next > 0.0) ? dt_next / dt_prev : 1.0;
  const Vector6d step = local(prev2.pose, prev1.pose);  // body-frame motion over one step
  return normalized(retract(prev1.pose, scale * step));
}

}  // namespace form
