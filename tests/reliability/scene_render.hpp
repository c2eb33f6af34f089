#pragma once
// Hard cases the simulator has no option for, made by raycasting its scenes along custom
// trajectories: a static sensor, a sudden spin in place, a sensor far from the structure.
// Each column is fired from the pose at its own time (motion distortion), points are in the
// sensor frame of that time, and scan.times holds the offsets, as the simulator does.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "form/error.hpp"
#include "form/estimator.hpp"
#include "form/scan.hpp"
#include "form_sim/simulator.hpp"

namespace form_reliability {

using PoseAt = std::function<form::Pose(double)>;  // world_T_sensor at time t

inline form::sim::SimOptions vlp16(const std::string& scene, const std::string& motion, double duration) {
  form::sim::SimOptions o;
  o.scene = scene;
  o.sensor = "vlp16";
  o.motion = motion;
  o.cols = 512;
  o.duration = duration;
  o.seed = 7;
  return o;
}

// The scan starting at `stamp`, noiseless, from the trajectory `pose_at` in `sim`'s world.
inline form::Scan render(const form::sim::Simulator& sim, const PoseAt& pose_at, double stamp, double max_range = 100.0) {
  const form::sim::SensorModel& m = sim.sensor();
  std::vector<Eigen::Vector3f> points(static_cast<size_t>(m.rows * m.cols), Eigen::Vector3f::Constant(NAN));
  std::vector<float> times(points.size(), 0.0f);
  for (int c = 0; c < m.cols; ++c) {
    const double dt = c / (m.cols * m.rate_hz);
    const form::Pose pose = pose_at(stamp + dt);
    for (int r = 0; r < m.rows; ++r) {
      const Eigen::Vector3d d = m.direction(r, c);
      const double range = sim.raycast(pose.translation(), pose.linear() * d, std::min(max_range, m.max_range));
      const size_t k = static_cast<size_t>(r * m.cols + c);
      times[k] = static_cast<float>(dt);
      if (std::isfinite(range) && range >= m.min_range) points[k] = (d * range).cast<float>();
    }
  }
  return form::make_scan(m.rows, m.cols, std::move(points), std::move(times));
}

inline form::Pose yaw(double angle) {
  form::Pose p = form::Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

// Errors of a run against the truth, both expressed relative to the first scan.
struct RunErrors {
  int registered = 0, rejected = 0;
  bool finite = true;
  double max_translation = 0.0;  // [m]
  double final_translation = 0.0;
  double max_rotation_deg = 0.0;
  double path_length = 0.0;  // true distance travelled [m]
};

// Registers `scans` (stamp i / rate) and compares each causal pose with `truth` at its stamp.
inline RunErrors run_and_compare(const std::vector<form::Scan>& scans, double rate, const PoseAt& truth,
                                 const form::Config& config = form::Config()) {
  RunErrors e;
  form::Estimator estimator(config);
  const form::Pose t0_inv = truth(0.0).inverse();
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < scans.size(); ++i) {
    const double stamp = static_cast<double>(i) / rate;
    form::Pose pose;
    try {
      pose = estimator.register_scan(scans[i], stamp);
    } catch (const form::Error&) {
      ++e.rejected;
      continue;
    }
    ++e.registered;
    const form::Pose want = t0_inv * truth(stamp);
    e.finite = e.finite && pose.matrix().allFinite();
    const double dt = (pose.translation() - want.translation()).norm();
    const double dr = Eigen::AngleAxisd(want.linear().transpose() * pose.linear()).angle() * 180.0 / M_PI;
    e.max_translation = std::max(e.max_translation, dt);
    e.max_rotation_deg = std::max(e.max_rotation_deg, dr);
    e.final_translation = dt;
    e.path_length += (want.translation() - previous).norm();
    previous = want.translation();
  }
  return e;
}

}  // namespace form_reliability
