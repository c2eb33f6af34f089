#pragma once
// Ground-truth sensor motions: a path (path.hpp), a speed profile along it, and
// motion-specific body motion on top, all sums of smooth functions (C2 or better).
//
//   car       5-15 m/s, street turns, sensor 1.8 m above ground, slight suspension motion
//   handheld  walking ~1.3 m/s, step bobbing (~2 Hz), sway, angular jitter, 1.5 m high
//   atv       3-8 m/s on winding tracks, bumps, roll and pitch of several degrees, 1.3 m
//
// The body follows the terrain tilt (pitch/roll from the ground gradient). Poses here are
// in the scene ("terrain") frame: x forward at the start, z up, origin on the ground below
// the sensor's start. The simulator re-expresses them so that the pose at t = 0 is identity.
#include <string>
#include <vector>

#include "form/lie.hpp"
#include "form_sim/path.hpp"
#include "form_sim/terrain.hpp"

namespace form::sim {

struct Wave {
  double amplitude = 0.0;
  double omega = 0.0;  // [rad/s]
  double phase = 0.0;
};
double wave_sum(const std::vector<Wave>& waves, double t);

std::vector<std::string> motion_names();

class Motion {
 public:
  Motion() = default;
  // `scene` shapes the path (the corridor is straight); `duration` sets how far it goes.
  Motion(const std::string& name, const std::string& scene, double duration, std::uint64_t seed);

  form::Pose pose(double t, const Terrain& terrain) const;  // terrain frame
  double arc_length(double t) const;                        // along the path at time t
  double speed(double t) const;                             // d arc_length / dt

  const Path& path() const { return path_; }
  double clearance() const { return clearance_; }  // free radius objects must keep from the path
  double height() const { return height_; }        // sensor height above the ground

 private:
  Path path_;
  double height_ = 1.8;
  double clearance_ = 2.5;
  double v_mean_ = 10.0;
  std::vector<Wave> speed_, bob_, sway_, roll_, pitch_, yaw_;
};

}  // namespace form::sim
