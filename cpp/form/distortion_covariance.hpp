#pragma once
// Beyond the paper: the part of a pose's uncertainty the information matrix leaves out.
// Each scan's residuals share one error, that of the velocity its points were deskewed
// with, and the information treats them as independent. Measured on simulated 10 s
// sequences (README, "Covariances"): without motion distortion the information alone is
// consistent or conservative (relative-pose NEES mean 0.1-1.9 over four scenes, 6 expected);
// with distortion it is overconfident by 1.4x (car) to 540x (ATV).
//
// Model. The deskew error of scan k moves all its points alike, so its rigid part acts as
// an offset b_k of the scan's pose, b_k ~ N(0, D_k). Let nu be the change of the sensor's
// velocity from one sweep to the next times the sweep time ([rad; m], small angles):
// - the newest scan is deskewed with the previous sweep's velocity, so a point at time tau
//   of a sweep of length T is off by nu tau / T, on average nu / 2: D = diag(E[nu^2]) / 4;
// - an older scan is deskewed with the chord to the next pose; at constant acceleration
//   the path leaves the chord by a tau (tau - T) / 2, on average -a T^2 / 12 = -nu / 12:
//   D = diag(E[nu^2]) / 144;
// - a scan without per-point times is not deskewed: as the newest (its half-sweep offset,
//   common to all scans, is not modelled).
// E[nu^2] is the mean over the consecutive scans of the window, per component; before
// three scans in a row exist, the change from rest (the estimator starts from rest).
// The estimator does not know b, so its error covariance is the consider covariance
// P = H^-1 + H^-1 F D F H^-1 (F: the match-factor part of H; WindowCovariance).
#include <vector>

#include "form/lie.hpp"

namespace form {

struct DistortionScan {
  int id = 0;          // consecutive ids are consecutive sweeps
  double stamp = 0.0;  // sweep start [s]
  Pose pose = Pose::Identity();
  bool deskewed = false;
};

// Mean squared per-sweep velocity change nu (per component, [rad^2; m^2]) over the runs
// of consecutive scans in `scans` (sorted by id). Without three in a row: the squared
// motion of the newest consecutive pair (a change from rest); else zero.
Vector6d velocity_change_variance(const std::vector<DistortionScan>& scans);

// D_k of each scan (same order), the newest being scans.back().
std::vector<Matrix6d> distortion_covariances(const std::vector<DistortionScan>& scans);

}  // namespace form
