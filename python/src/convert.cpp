#include "convert.hpp"

#include <cmath>

#include "form/error.hpp"

namespace form::py {
namespace {

std::string shape_text(const pyb::array& a) {
  std::string s = "(";
  for (pyb::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// Any array-like as an ndarray, checking its dtype kind ('f' floats, 'iu' integers).
pyb::array checked(const pyb::handle& obj, const std::string& what, const std::string& kinds, const char* expected) {
  if (obj.is_none()) throw pyb::type_error(what + ": expected an array, got None");
  pyb::array a;
  try {
    a = pyb::array::ensure(obj);
  } catch (const pyb::error_already_set&) {
    a = pyb::array();
  }
  if (!a) throw pyb::type_error(what + ": expected an array, got " + std::string(pyb::str(pyb::type::of(obj).attr("__name__"))));
  const char kind = a.dtype().kind();
  const bool ok_size = kind != 'f' || a.dtype().itemsize() == 4 || a.dtype().itemsize() == 8;
  if (kinds.find(kind) == std::string::npos || !ok_size) {
    throw pyb::value_error(what + ": expected " + expected + ", got dtype " + std::string(pyb::str(a.dtype())));
  }
  return a;
}

}  // namespace

F32Array as_float32(const pyb::handle& obj, const std::string& what) {
  pyb::array a = checked(obj, what, "f", "float32 or float64");
  return F32Array::ensure(a);
}

F64Array as_float64(const pyb::handle& obj, const std::string& what) {
  pyb::array a = checked(obj, what, "f", "float32 or float64");
  return F64Array::ensure(a);
}

I64Array as_int64(const pyb::handle& obj, const std::string& what) {
  pyb::array a = checked(obj, what, "iu", "an integer array");
  return I64Array::ensure(a);
}

form::Scan to_scan(const ScanInput& in) {
  if (pyb::isinstance<form::Scan>(in.points)) {
    if (!in.rings.is_none() || !in.times.is_none() || !in.columns.is_none()) {
      throw pyb::value_error("points: a form.Scan carries its own rings and times; pass no rings/times/columns");
    }
    return in.points.cast<form::Scan>();
  }
  const auto pts = as_float32(in.points, "points");
  const bool grid = pts.ndim() == 3;
  if (!((grid && pts.shape(2) == 3) || (pts.ndim() == 2 && pts.shape(1) == 3))) {
    throw pyb::value_error("points: expected shape (rows, cols, 3) or (N, 3), got " + shape_text(pts));
  }
  const pyb::ssize_t n = grid ? pts.shape(0) * pts.shape(1) : pts.shape(0);
  if (n == 0) throw pyb::value_error("points: the array is empty");
  F32Array times;
  if (!in.times.is_none()) {
    times = as_float32(in.times, "times");
    if (times.size() != n || !(times.ndim() == pts.ndim() - 1 || times.ndim() == 1)) {
      throw pyb::value_error("times: expected one time per point (" + std::to_string(n) + "), got shape " +
                             shape_text(times));
    }
  }
  if (grid) {
    if (!in.rings.is_none() || !in.columns.is_none()) {
      throw pyb::value_error("rings/columns: only for (N, 3) points; an organized (rows, cols, 3) array has them");
    }
    const auto rows = static_cast<int>(pts.shape(0)), cols = static_cast<int>(pts.shape(1));
    const float* t = in.times.is_none() ? nullptr : times.data();
    return form::make_scan(rows, cols, pts.data(), t);
  }
  if (!(std::isfinite(in.rate_hz) && in.rate_hz > 0)) throw pyb::value_error("rate_hz: must be a positive number of sweeps per second");
  if (in.rings.is_none()) {
    throw pyb::value_error("rings: (N, 3) points need per-point ring indices (or pass an organized (rows, cols, 3) array)");
  }
  io::RawCloud cloud;
  cloud.origin = "points";
  cloud.xyz.resize(static_cast<size_t>(n));
  const float* p = pts.data();
  for (pyb::ssize_t i = 0; i < n; ++i) cloud.xyz[static_cast<size_t>(i)] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
  const auto fill = [&](const pyb::object& obj, const char* name, std::vector<int>& out) {
    const auto idx = as_int64(obj, name);
    if (idx.ndim() != 1 || idx.shape(0) != n) {
      throw pyb::value_error(std::string(name) + ": expected shape (" + std::to_string(n) + ",), got " + shape_text(idx));
    }
    out.resize(static_cast<size_t>(n));
    for (pyb::ssize_t i = 0; i < n; ++i) {
      const long long v = idx.data()[i];
      if (v < 0 || v > 1 << 20) throw pyb::value_error(std::string(name) + ": index " + std::to_string(v) + " at point " + std::to_string(i) + " is out of range");
      out[static_cast<size_t>(i)] = static_cast<int>(v);
    }
  };
  fill(in.rings, "rings", cloud.ring);
  if (!in.columns.is_none()) fill(in.columns, "columns", cloud.column);
  if (!in.times.is_none()) cloud.time.assign(times.data(), times.data() + n);
  // A grid size given with explicit columns is the cloud's own (organize() then trusts them).
  cloud.rows = in.rows;
  cloud.cols = in.cols;
  io::OrganizeOptions options;
  options.rows = in.rows;
  options.cols = in.cols;
  options.rate_hz = in.rate_hz;
  return io::organize(cloud, options);
}

pyb::array_t<double> to_array(const form::Pose& pose) {
  pyb::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  const Eigen::Matrix4d& T = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T(r, c);
  return out;
}

namespace {
form::Pose pose_from(const double* m, const std::string& what) {
  form::Pose X = form::Pose::Identity();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m[4 * r + c];
    X.translation()(r) = m[4 * r + 3];
  }
  if (!R.allFinite() || !X.translation().allFinite()) throw pyb::value_error(what + ": pose has non-finite entries");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0) {
    throw pyb::value_error(what + ": the 3x3 block is not a rotation");
  }
  X.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  return X;
}
}  // namespace

form::Pose to_pose(const pyb::handle& obj, const std::string& what) {
  const auto a = as_float64(obj, what);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw pyb::value_error(what + ": expected a 4x4 array, got " + shape_text(a));
  return pose_from(a.data(), what);
}

pyb::array_t<double> to_array(const std::vector<form::Pose>& poses) {
  pyb::array_t<double> out({static_cast<pyb::ssize_t>(poses.size()), pyb::ssize_t{4}, pyb::ssize_t{4}});
  double* d = out.mutable_data();
  for (const form::Pose& X : poses) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) *d++ = X.matrix()(r, c);
  }
  return out;
}

std::vector<form::Pose> to_poses(const pyb::handle& obj, const std::string& what) {
  const auto a = as_float64(obj, what);
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4) throw pyb::value_error(what + ": expected shape (K, 4, 4), got " + shape_text(a));
  std::vector<form::Pose> out;
  out.reserve(static_cast<size_t>(a.shape(0)));
  for (pyb::ssize_t k = 0; k < a.shape(0); ++k) out.push_back(pose_from(a.data() + 16 * k, what + "[" + std::to_string(k) + "]"));
  return out;
}

pyb::array_t<double> to_array(const std::vector<Eigen::Vector3d>& v) {
  pyb::array_t<double> out({static_cast<pyb::ssize_t>(v.size()), pyb::ssize_t{3}});
  double* d = out.mutable_data();
  for (const Eigen::Vector3d& p : v) {
    *d++ = p.x();
    *d++ = p.y();
    *d++ = p.z();
  }
  return out;
}

io::Trajectory to_trajectory(const pyb::handle& stamps, const pyb::handle& poses, const std::string& what) {
  const auto t = as_float64(stamps, what + " stamps");
  if (t.ndim() != 1) throw pyb::value_error(what + " stamps: expected shape (K,), got " + shape_text(t));
  const std::vector<form::Pose> X = to_poses(poses, what + " poses");
  if (X.size() != static_cast<size_t>(t.shape(0))) {
    throw pyb::value_error(what + ": " + std::to_string(t.shape(0)) + " stamps but " + std::to_string(X.size()) + " poses");
  }
  io::Trajectory out(X.size());
  for (size_t k = 0; k < X.size(); ++k) {
    out[k] = {t.data()[k], X[k]};
    if (!std::isfinite(out[k].stamp)) throw pyb::value_error(what + ": stamp " + std::to_string(k) + " is not finite");
    if (k > 0 && !(out[k].stamp > out[k - 1].stamp)) {
      throw pyb::value_error(what + ": stamps must strictly increase (stamp " + std::to_string(k) + ")");
    }
  }
  return out;
}

io::Trajectory to_trajectory(const pyb::handle& obj, const std::string& what) {
  if (pyb::isinstance<Trajectory>(obj)) return obj.cast<const Trajectory&>().poses;
  const pyb::object fspath = pyb::module_::import("os").attr("fspath");
  if (pyb::isinstance<pyb::str>(obj) || pyb::hasattr(obj, "__fspath__")) {
    return io::read_trajectory(fspath(obj).cast<std::string>());
  }
  if ((pyb::isinstance<pyb::tuple>(obj) || pyb::isinstance<pyb::list>(obj)) && pyb::len(obj) == 2) {
    const pyb::sequence seq = obj.cast<pyb::sequence>();
    return to_trajectory(seq[0], seq[1], what);
  }
  throw pyb::type_error(what + ": expected a form.Trajectory, a (stamps, poses) pair or a file path");
}

}  // namespace form::py
