#pragma once
// Beyond the paper: the part of a pose's uncertainty the information matrix leaves out.
// Each scan's residuals share one error, that of the velocity its points were deskewed
// with, and the information treats them as independent. Measured on simulated 10 s
// sequences (docs/measurements.md, "Covariances"): without motion distortion the information alone is
// consistent or conservative (relative-pose NEES mean 0.1-1.9 over four scenes, 6 expected);
// with distortion it is overconfident by 1.4x (car) to 540x (ATV).
//
// Model. The deskew error of scan k moves all its points alike, so its rigid part acts as
// an offset b_k of the scan's pose, b_k ~ N(0, D). Let nu be the change of the sensor's
// velocity from one sweep to the next times the sweep time ([rad; m], small angles). A
// scan is registered while it is the newest, deskewed with the previous sweep's velocity,
// so a point at time tau of a sweep of length T is off by nu tau / T, on average nu / 2:
// D = diag(E[nu^2]) / 4. The same D is kept for the scan's whole time in the window: the
// later repair of its deskew (with the chord to the next pose) leaves the error it was
// registered with mostly in place, because the scans after it were matched to it. Measured
// (docs/measurements.md, "Covariances"): D / 144, the chord's own error, made the smoothed poses
// overconfident (absolute NEES mean 24-8500 over four scenes vs 8-550 with D). A scan without
// point times (not deskewed) gets the same D; its half-sweep offset, common to all scans,
// is not modelled.
// E[nu^2] is the mean over the consecutive scans of the window, per component; the
// estimator takes the larger of it at the smoothed poses and at the poses the ICP loops
// registered (the smoothed ones alone left car drives' relative NEES over 5 scans
// 1.2-1.4x too high, 2.3-3.8x with the velocity prior). Before three scans in a row
// exist, the change from rest (the estimator starts from rest).
// The estimator does not know b, so its error covariance is the consider covariance
// P = H^-1 + H^-1 F D F H^-1 (F: the match-factor part of H; WindowCovariance).
#include <vector>

#include "form/lie.hpp"

namespace form {

struct DistortionScan {
  int id = 0;          // consecutive ids are consecutive sweeps
  double stamp = 0.0;  // sweep start [s]
  Pose pose = Pose::Identity();
};

// Mean squared per-sweep velocity change nu (per component, [rad^2; m^2]) over the runs
// of consecutive scans in `scans` (sorted by id). Without three in a row: the squared
// motion of the newest consecutive pair (a change from rest); else zero.
Vector6d velocity_change_variance(const std::vector<DistortionScan>& scans);

// D, the covariance of every window scan's distortion offset: diag(E[nu^2]) / 4.
Matrix6d distortion_covariance(const std::vector<DistortionScan>& scans);

// The same for scans whose velocity was estimated from their own distortion
// (estimate_scan_velocity): nu is then the estimate's error, measured once the next pose is
// known as (estimate - chord to the next pose) times the sweep time (`squared_nu`, one per
// such scan, per component). The chord's own error is in it too, so this errs on the safe
// side. D = diag(mean squared_nu) / 4; zero when there is none.
Matrix6d estimated_distortion_covariance(const std::vector<Vector6d>& squared_nu);

// D with each 3-block (rotation, position) made isotropic at its largest diagonal entry. For
// an estimated velocity before any check: the lagged model at the start of a run (the
// velocity itself, a change from rest) bounds the estimate's error but not its direction
// (measured: the second scan's relative pose on a forest ATV ride, 0.14 deg off in pitch
// where that D allowed 0.002 deg, NEES 6350).
Matrix6d isotropic_blocks(const Matrix6d& D);

}  // namespace form
