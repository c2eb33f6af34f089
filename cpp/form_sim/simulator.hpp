#pragma once
// The LiDAR simulator: a procedural scene, a sensor and a smooth ground-truth motion,
// all determined by SimOptions (same options and seed -> bit-identical scans).
//
// Frames: the world frame is the sensor frame at t = 0 (pose_at(0) is identity; x forward,
// z up). Scan i starts at stamp i / rate. With distortion on (default) column c is fired at
// stamp + c / (cols * rate) from the pose at that time, and its points are expressed in the
// sensor frame of that time, as a real spinning sensor reports them; scan.times holds the
// offsets. With distortion off every column is fired from the pose at the stamp and the
// times are 0. Invalid cells (no return, out of range, dropout) hold NaN with valid = 0.
#include <cstdint>
#include <string>
#include <vector>

#include "form/lie.hpp"
#include "form/scan.hpp"
#include "form_sim/motion.hpp"
#include "form_sim/moving_objects.hpp"
#include "form_sim/scene.hpp"
#include "form_sim/sensor_model.hpp"
#include "form_sim/terrain.hpp"

namespace form::sim {

std::vector<std::string> scene_names();   // "urban", "campus", "forest", "corridor"
std::vector<std::string> motion_names();  // "car", "handheld", "atv"
std::vector<std::string> sensor_names();

struct SimOptions {
  std::string scene = "urban";
  std::string sensor = "hdl64";
  std::string motion = "car";
  double duration = 30.0;  // [s]
  double rate_hz = 10.0;   // sweeps per second
  std::uint64_t seed = 1;
  bool distortion = true;  // fire each column at its own time (motion distortion)
  bool noise = true;       // range noise, dropouts, outliers
  int cols = 0;            // columns per sweep; 0 = the sensor's default
  // Moving clutter (moving_objects.hpp): cars and pedestrians travelling beside the path.
  int moving_objects = 0;
  // Probability that a return has a random (too short) range; < 0 = the sensor's default.
  double outlier_rate = -1.0;
  // Head rotation: false = counter-clockwise seen from above (default), true = clockwise;
  // and the azimuth of the sweep's first column [deg, in [-360, 360]].
  bool clockwise = false;
  double start_azimuth_deg = 0.0;
};

struct SimScan {
  form::Scan scan;
  double stamp = 0.0;                        // sweep start [s]
  form::Pose pose = form::Pose::Identity();  // ground truth world_T_sensor at the sweep start
};

class Simulator {
 public:
  // Throws form::Error on unknown names or out-of-range numbers.
  explicit Simulator(const SimOptions& options);

  int num_scans() const;
  // Thread-safe; depends only on (options, index).
  SimScan scan(int index) const;
  form::Pose pose_at(double t) const;  // ground truth world_T_sensor
  const SensorModel& sensor() const { return sensor_; }
  const SimOptions& options() const { return options_; }

  // Ground-truth queries in the world frame (for tests and checks).
  double surface_distance(const Eigen::Vector3d& p_world) const;
  bool is_free(const Eigen::Vector3d& p_world) const;
  // Exact range along a world-frame ray, or kNoHit.
  double raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range) const;
  const Scene& scene() const { return scene_; }
  const std::vector<MovingObject>& moving_objects() const { return moving_; }
  // The moving objects' solids at time t, in the scene frame (as scene()).
  std::vector<Primitive> moving_solids(double t) const;  // in the scene frame: scene_T_world() maps into it
  const form::Pose& scene_T_world() const { return scene_T_world_; }

 private:
  form::Pose scene_pose(double t) const;  // scene_T_sensor

  SimOptions options_;
  SensorModel sensor_;
  Terrain terrain_;
  Motion motion_;
  Scene scene_;
  form::Pose scene_T_world_ = form::Pose::Identity();
  std::vector<Eigen::Vector3d> directions_;  // per cell, sensor frame
  std::vector<MovingObject> moving_;
};

}  // namespace form::sim
