#pragma once
// The FORM pipeline (paper Fig. 2): extract features, predict the pose, match and solve
// the semi-linearized window (ICP loop), full nonlinear solve, keyscan management and
// marginalization, and the map repaired from the smoothed poses for the next scan.
#include <memory>
#include <vector>

#include "form/config.hpp"
#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/scan.hpp"

namespace form {

enum class FeatureType : int { Planar = 0, Point = 1 };

struct MapPoint {
  Eigen::Vector3d position;  // world frame, from the current smoothed pose of its scan
  int scan = 0;
  FeatureType type = FeatureType::Planar;
};

struct SmoothedPose {
  int scan = 0;
  double stamp = 0.0;
  Pose pose = Pose::Identity();
  // With Config::compute_covariance: the marginal covariance of `pose` (see
  // current_covariance() for frame and order); zero otherwise.
  Matrix6d covariance = Matrix6d::Zero();
};

// What happened while registering one scan. Times in milliseconds.
struct ScanStats {
  int scan = 0;
  double stamp = 0.0;
  int planar_features = 0;
  int point_features = 0;
  int planar_matches = 0;  // in the last ICP iteration
  int point_matches = 0;
  int icp_iterations = 0;
  int icp_cycles = 0;  // 1 when the ICP loop stopped on returning to an earlier pose
  int semilinear_lm_iterations = 0;  // summed over the ICP loop
  int full_lm_iterations = 0;
  int window_size = 0;  // poses in the window after marginalization
  int keyscans = 0;
  int map_points = 0;
  double ms_extract = 0, ms_map = 0, ms_match = 0, ms_semilinear = 0, ms_full = 0, ms_marginalize = 0, ms_total = 0;
  double ms_normals = 0;  // the normal-estimation part of ms_extract
  // Real-time budget (Config::time_budget_ms; defaults when it is off).
  double feature_fraction = 1.0;  // share of planar_feats_per_sector this scan used
  bool icp_budget_stop = false;   // the ICP loop stopped at the budget's deadline
  bool lm_budget_stop = false;    // the full solve's LM loop stopped at the budget's deadline
                                  // (with full_lm_iterations 0: not started, see time_budget.hpp)
  bool lm_budget_cap = false;     // the full solve was limited to one LM iteration
  int keyscan_budget_cap = 0;     // keyscans the window could keep this scan (0: no cap)
  bool late = false;              // ms_total exceeded the budget
  double ms_covariance = 0;  // part of ms_total; 0 unless Config::compute_covariance
  // Config::estimate_scan_velocity: this scan's velocity was estimated (the gate was open).
  bool velocity_estimated = false;
  // Config::joint_deskew: sweeps deskewed inside this scan's full solve.
  int linked_sweeps = 0;
};

class Estimator {
 public:
  explicit Estimator(const Config& config = Config());
  ~Estimator();
  Estimator(Estimator&&) noexcept;
  Estimator& operator=(Estimator&&) noexcept;

  // Registers the next scan, taken at `stamp` [s] (sweep start); returns its pose in the
  // world frame (the first scan's frame). Throws form::Error on bad input (wrong grid size,
  // no valid point, no features, a stamp not after the previous one); the estimator is
  // then unchanged and the next scan can be registered.
  Pose register_scan(const Scan& scan, double stamp);

  const Pose& current_pose() const;
  // With Config::compute_covariance, the marginal covariance of current_pose() after the
  // full solve: 6x6, of the right increment [omega; v] of lie.hpp (rotation [rad] about
  // the pose's own sensor axes, then position [m] in those axes; truth = retract(pose, d)),
  // relative to the world frame fixed by the first pose. With disable_smoothing it is
  // conditional on the other (fixed) window poses. Includes the drift of Config::drift_*
  // (drift.hpp; relative_covariance does not). Throws form::Error when not computed.
  const Matrix6d& current_covariance() const;
  // Covariance of local(X_scan, X_current), the current pose relative to window scan
  // `scan`, same convention (from the joint covariance; with disable_smoothing the other
  // pose is fixed). Throws form::Error when not computed or `scan` is not in the window.
  Matrix6d relative_covariance(int scan) const;
  const ScanStats& last_stats() const;
  int num_scans() const;  // scans registered so far
  const Config& config() const;

  // Current estimates of the scans in the window, oldest first.
  std::vector<SmoothedPose> window_poses() const;
  // Final poses of the scans that left the window since the last call (oldest first).
  std::vector<SmoothedPose> pop_smoothed();
  // The world map: the map keypoints of every window scan at its smoothed pose.
  std::vector<MapPoint> world_map() const;
  // Keypoints of the last scan, in its own frame.
  const Features& last_features() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace form
