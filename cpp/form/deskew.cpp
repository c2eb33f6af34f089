#include "form/deskew.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

namespace form {

Vector6d velocity_between(const Pose& a, double ta, const Pose& b, double tb) {
  const double dt = tb - ta;
  if (!(dt > 1e-9)) return Vector6d::Zero();
  return local(a, b) / dt;
}

Vector6d velocity_through(const Pose& prev, double t_prev, const Pose& own, double t_own, const Pose& next,
                          double t_next) {
  const std::array<double, 3> t = {t_prev - t_own, 0.0, t_next - t_own};
  const std::array<Vector6d, 3> x = {local(own, prev), Vector6d::Zero(), local(own, next)};
  const double tm = (t[0] + t[1] + t[2]) / 3.0;
  const Vector6d xm = (x[0] + x[1] + x[2]) / 3.0;
  double stt = 0.0;
  Vector6d stx = Vector6d::Zero();
  for (size_t i = 0; i < 3; ++i) {
    stt += (t[i] - tm) * (t[i] - tm);
    stx += (t[i] - tm) * (x[i] - xm);
  }
  if (!(stt > 1e-18)) return Vector6d::Zero();
  return stx / stt;
}

FeatureTimes feature_times(const Scan& scan, const Features& f) {
  FeatureTimes t;
  if (!scan.has_times()) return t;
  t.planar.reserve(f.planar_index.size());
  t.point.reserve(f.point_index.size());
  for (int i : f.planar_index) t.planar.push_back(scan.times[static_cast<size_t>(i)]);
  for (int i : f.point_index) t.point.push_back(scan.times[static_cast<size_t>(i)]);
  // All features at one time: the sweep was taken at once (or its times are a placeholder);
  // there is nothing to deskew and no velocity to see in it, so it is treated as rigid.
  const float first = !t.planar.empty() ? t.planar.front() : !t.point.empty() ? t.point.front() : 0.0f;
  const auto same = [first](float v) { return v == first; };
  if (std::all_of(t.planar.begin(), t.planar.end(), same) && std::all_of(t.point.begin(), t.point.end(), same)) {
    t.planar.clear();
    t.point.clear();
  }
  return t;
}

namespace {
// out gets raw's indices and arrays of raw's sizes (kept allocations when reused).
void size_like(const Features& raw, Features& out) {
  out.planar_index = raw.planar_index;
  out.point_index = raw.point_index;
  out.planar_points.resize(raw.planar_points.size());
  out.planar_normals.resize(raw.planar_normals.size());
  out.point_points.resize(raw.point_points.size());
}
}  // namespace

void deskew(const Features& raw, const FeatureTimes& times, const Vector6d& velocity, Features& out) {
  size_like(raw, out);
  if (times.empty() || velocity.isZero(0.0)) {
    out.planar_points = raw.planar_points;
    out.planar_normals = raw.planar_normals;
    out.point_points = raw.point_points;
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, raw.planar_points.size(), 1024), [&](const auto& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Pose T = motion_at(velocity, times.planar[i]);
      out.planar_points[i] = T * raw.planar_points[i];
      out.planar_normals[i] = T.linear() * raw.planar_normals[i];
    }
  });
  for (size_t i = 0; i < raw.point_points.size(); ++i) {
    out.point_points[i] = motion_at(velocity, times.point[i]) * raw.point_points[i];
  }
}

void deskew(const Features& raw, const FeatureTimes& times, const SweepMotion& motion, Features& out) {
  size_like(raw, out);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, raw.planar_points.size(), 1024), [&](const auto& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      out.planar_points[i] = raw.planar_points[i];
      out.planar_normals[i] = raw.planar_normals[i];
      motion.apply(times.planar[i], out.planar_points[i], &out.planar_normals[i]);
    }
  });
  for (size_t i = 0; i < raw.point_points.size(); ++i) {
    out.point_points[i] = raw.point_points[i];
    motion.apply(times.point[i], out.point_points[i]);
  }
}

}  // namespace form
