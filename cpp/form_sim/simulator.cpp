#include "form_sim/simulator.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "form/error.hpp"
#include "form_sim/rng.hpp"
#include "form_sim/scene_builder.hpp"

namespace form::sim {
namespace {

void check_name(const std::string& what, const std::string& name, const std::vector<std::string>& valid) {
  if (std::find(valid.begin(), valid.end(), name) != valid.end()) return;
  std::string list;
  for (const std::string& n : valid) list += (list.empty() ? "" : ", ") + n;
  throw form::Error("sim: unknown " + what + " '" + name + "' (valid: " + list + ")");
}

}  // namespace

Simulator::Simulator(const SimOptions& options) : options_(options) {
  check_name("scene", options.scene, scene_names());
  check_name("motion", options.motion, motion_names());
  sensor_ = sensor_model(options.sensor);
  if (!(options.duration > 0.0) || options.duration > 3600.0)
    throw form::Error("sim: duration must be in (0, 3600] s, got " + std::to_string(options.duration));
  if (!(options.rate_hz >= 1.0) || options.rate_hz > 50.0)
    throw form::Error("sim: rate must be in [1, 50] Hz, got " + std::to_string(options.rate_hz));
  if (options.cols != 0 && (options.cols < 16 || options.cols > 8192))
    throw form::Error("sim: cols must be 0 (sensor default) or in [16, 8192], got " + std::to_string(options.cols));
  if (options.cols != 0) sensor_.cols = options.cols;
  if (options.moving_objects < 0 || options.moving_objects > 1000)
    throw form::Error("sim: moving_objects must be in [0, 1000], got " + std::to_string(options.moving_objects));
  if (!(options.outlier_rate < 0.0 || options.outlier_rate <= 0.5))
    throw form::Error("sim: outlier_rate must be < 0 (sensor default) or in [0, 0.5], got " +
                      std::to_string(options.outlier_rate));
  if (options.outlier_rate >= 0.0) sensor_.outlier = options.outlier_rate;
  if (!(std::abs(options.start_azimuth_deg) <= 360.0))
    throw form::Error("sim: start_azimuth_deg must be in [-360, 360], got " + std::to_string(options.start_azimuth_deg));
  sensor_.spin = options.clockwise ? -1 : 1;
  sensor_.start_azimuth_deg = options.start_azimuth_deg;
  sensor_.rate_hz = options.rate_hz;

  Rng terrain_rng(options.seed, 0x7465727261696eULL);  // "terrain"
  terrain_ = make_terrain(options.scene, terrain_rng);
  motion_ = Motion(options.motion, options.scene, options.duration + 1.0, options.seed);
  SceneRegion region;
  region.s_begin = std::min(0.0, motion_.arc_length(0.0));
  region.s_end = motion_.arc_length(options.duration + 1.0);
  region.reach = sensor_.max_range;
  region.clearance = motion_.clearance();
  scene_ = build_scene(options.scene, terrain_, motion_.path(), region, options.seed);
  scene_T_world_ = motion_.pose(0.0, terrain_);
  moving_ = make_moving_objects(options.moving_objects, motion_, options.duration, options.seed);

  directions_.resize(static_cast<size_t>(sensor_.rows) * sensor_.cols);
  for (int r = 0; r < sensor_.rows; ++r)
    for (int c = 0; c < sensor_.cols; ++c) directions_[static_cast<size_t>(r) * sensor_.cols + c] = sensor_.direction(r, c);
}

int Simulator::num_scans() const { return static_cast<int>(std::floor(options_.duration * options_.rate_hz + 1e-9)); }

form::Pose Simulator::scene_pose(double t) const { return motion_.pose(t, terrain_); }

form::Pose Simulator::pose_at(double t) const { return scene_T_world_.inverse() * scene_pose(t); }

SimScan Simulator::scan(int index) const {
  if (index < 0 || index >= num_scans())
    throw form::Error("sim: scan index " + std::to_string(index) + " out of range [0, " + std::to_string(num_scans()) + ")");
  const int rows = sensor_.rows, cols = sensor_.cols;
  const double period = sensor_.period();
  SimScan out;
  out.stamp = index * period;
  out.pose = pose_at(out.stamp);
  form::Scan& scan = out.scan;
  scan.rows = rows;
  scan.cols = cols;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  scan.points.assign(static_cast<size_t>(rows) * cols, Eigen::Vector3f::Constant(nan));
  scan.times.assign(static_cast<size_t>(rows) * cols, 0.0f);
  scan.valid.assign(static_cast<size_t>(rows) * cols, 0);

  tbb::parallel_for(tbb::blocked_range<int>(0, cols, 8), [&](const tbb::blocked_range<int>& range) {
    std::vector<Primitive> movers;  // the moving objects at this column's time
    for (int c = range.begin(); c != range.end(); ++c) {
      const double offset = options_.distortion ? period * c / cols : 0.0;
      const form::Pose pose = scene_pose(out.stamp + offset);
      if (!moving_.empty()) place_moving_objects(moving_, motion_.path(), terrain_, out.stamp + offset, movers);
      // One random stream per (scan, column): independent of scheduling.
      Rng rng(options_.seed, (static_cast<std::uint64_t>(index) << 20) + static_cast<std::uint64_t>(c) + 1);
      for (int r = 0; r < rows; ++r) {
        const size_t i = static_cast<size_t>(r) * cols + c;
        const Eigen::Vector3d& d = directions_[i];
        scan.times[i] = static_cast<float>(offset);  // the firing time, known for every cell
        const Ray ray{pose.translation(), pose.linear() * d};
        double range_m = scene_.raycast(ray, 0.0, sensor_.max_range);
        if (!movers.empty()) range_m = std::min(range_m, raycast_solids(movers, ray, std::min(range_m, sensor_.max_range)));
        if (range_m == kNoHit) continue;
        if (options_.noise) {
          const double u = rng.uniform();
          const double g = rng.normal();
          if (u < sensor_.dropout) continue;
          if (u < sensor_.dropout + sensor_.outlier) {
            range_m = rng.uniform(sensor_.min_range, std::max(sensor_.min_range, range_m));  // spurious early return
          } else {
            range_m += sensor_.range_sigma * g;
          }
        }
        if (range_m < sensor_.min_range || range_m > sensor_.max_range) continue;
        scan.points[i] = (range_m * d).cast<float>();
        scan.valid[i] = 1;
      }
    }
  });
  return out;
}

std::vector<Primitive> Simulator::moving_solids(double t) const {
  std::vector<Primitive> out;
  place_moving_objects(moving_, motion_.path(), terrain_, t, out);
  return out;
}

double Simulator::surface_distance(const Eigen::Vector3d& p_world) const {
  return scene_.surface_distance(scene_T_world_ * p_world);
}

bool Simulator::is_free(const Eigen::Vector3d& p_world) const { return scene_.is_free(scene_T_world_ * p_world); }

double Simulator::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range) const {
  return scene_.raycast({scene_T_world_ * origin, scene_T_world_.linear() * dir.normalized()}, 0.0, max_range);
}

}  // namespace form::sim
