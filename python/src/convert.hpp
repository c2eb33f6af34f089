#pragma once
// NumPy <-> form conversions shared by the binding files. Bad arrays raise ValueError /
// TypeError with the argument's name; nothing here can crash on a malformed array.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <string>
#include <vector>

#include "form/lie.hpp"
#include "form/scan.hpp"
#include "form_io/organize.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::py {

namespace pyb = pybind11;
using F32Array = pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>;
using F64Array = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;
using I64Array = pyb::array_t<long long, pyb::array::c_style | pyb::array::forcecast>;

// A float32/float64 array of any layout as a C-contiguous float32/float64 array (copied only
// when needed). Other dtypes raise ValueError naming `what`.
F32Array as_float32(const pyb::handle& obj, const std::string& what);
F64Array as_float64(const pyb::handle& obj, const std::string& what);
// Integer arrays (any integer dtype) as int64.
I64Array as_int64(const pyb::handle& obj, const std::string& what);

// A scan from an organized (rows, cols, 3) array, or from (N, 3) points with per-point rings
// (and optional columns) organized into a grid. `times`: per-point offsets from the sweep start
// [s], shaped like the points without the last axis. `scan_or_points` may also be a form.Scan.
struct ScanInput {
  pyb::object points;
  pyb::object rings = pyb::none();
  pyb::object times = pyb::none();
  pyb::object columns = pyb::none();
  int rows = 0, cols = 0;
  double rate_hz = 10.0;
};
form::Scan to_scan(const ScanInput& in);

// Pose <-> 4x4 array. A pose array must be 4x4 with a rotation block (re-orthonormalized).
pyb::array_t<double> to_array(const form::Pose& pose);
form::Pose to_pose(const pyb::handle& obj, const std::string& what);
pyb::array_t<double> to_array(const std::vector<form::Pose>& poses);  // (K, 4, 4)
std::vector<form::Pose> to_poses(const pyb::handle& obj, const std::string& what);  // (K, 4, 4)

// Eigen vectors -> (N, 3) arrays.
pyb::array_t<double> to_array(const std::vector<Eigen::Vector3d>& v);
template <typename T>
pyb::array_t<T> to_array(const std::vector<T>& v) {
  pyb::array_t<T> out(static_cast<pyb::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// form.Trajectory: stamped poses (a class of its own so it prints and converts cleanly).
struct Trajectory {
  io::Trajectory poses;
};
// A trajectory from a form.Trajectory, a (stamps, poses) pair or a file path.
io::Trajectory to_trajectory(const pyb::handle& obj, const std::string& what);
io::Trajectory to_trajectory(const pyb::handle& stamps, const pyb::handle& poses, const std::string& what);

}  // namespace form::py
