// form.Estimator: register scans given as NumPy arrays; poses, window, smoothed poses, map
// and per-scan statistics as arrays.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "features_view.hpp"
#include "form/estimator.hpp"

namespace form::py {
namespace {

// Stamped poses with their scan numbers (window or smoothed poses), as arrays.
struct PoseSet {
  std::vector<int> scan;
  std::vector<double> stamp;
  std::vector<Pose> pose;
  std::vector<Matrix6d> covariance;
};
PoseSet pose_set(const std::vector<SmoothedPose>& poses) {
  PoseSet out;
  for (const SmoothedPose& p : poses) {
    out.scan.push_back(p.scan);
    out.stamp.push_back(p.stamp);
    out.pose.push_back(p.pose);
    out.covariance.push_back(p.covariance);
  }
  return out;
}

// 6x6 covariances -> (K, 6, 6) or (6, 6).
pyb::array_t<double> covariance_array(const std::vector<Matrix6d>& v) {
  pyb::array_t<double> out({static_cast<pyb::ssize_t>(v.size()), pyb::ssize_t{6}, pyb::ssize_t{6}});
  auto m = out.mutable_unchecked<3>();
  for (size_t k = 0; k < v.size(); ++k)
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) m(static_cast<pyb::ssize_t>(k), r, c) = v[k](r, c);
  return out;
}
pyb::array_t<double> covariance_array(const Matrix6d& P) {
  pyb::array_t<double> out({6, 6});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) m(r, c) = P(r, c);
  return out;
}

// World-map keypoints with their scan number and feature type.
struct MapArrays {
  std::vector<Eigen::Vector3d> position;
  std::vector<int> scan;
  std::vector<std::int8_t> type;
};

pyb::dict stats_dict(const ScanStats& s) {
  pyb::dict d;
  d["scan"] = s.scan;
  d["stamp"] = s.stamp;
  d["planar_features"] = s.planar_features;
  d["point_features"] = s.point_features;
  d["planar_matches"] = s.planar_matches;
  d["point_matches"] = s.point_matches;
  d["icp_iterations"] = s.icp_iterations;
  d["icp_cycles"] = s.icp_cycles;
  d["semilinear_lm_iterations"] = s.semilinear_lm_iterations;
  d["full_lm_iterations"] = s.full_lm_iterations;
  d["window_size"] = s.window_size;
  d["keyscans"] = s.keyscans;
  d["map_points"] = s.map_points;
  d["ms_extract"] = s.ms_extract;
  d["ms_map"] = s.ms_map;
  d["ms_match"] = s.ms_match;
  d["ms_semilinear"] = s.ms_semilinear;
  d["ms_full"] = s.ms_full;
  d["ms_marginalize"] = s.ms_marginalize;
  d["ms_total"] = s.ms_total;
  d["ms_normals"] = s.ms_normals;
  d["feature_fraction"] = s.feature_fraction;
  d["icp_budget_stop"] = s.icp_budget_stop;
  d["late"] = s.late;
  d["lm_budget_cap"] = s.lm_budget_cap;
  d["lm_budget_stop"] = s.lm_budget_stop;
  d["keyscan_budget_cap"] = s.keyscan_budget_cap;
  d["ms_covariance"] = s.ms_covariance;
  d["velocity_estimated"] = s.velocity_estimated;
  d["linked_sweeps"] = s.linked_sweeps;
  return d;
}

void bind_results(pyb::module_& m) {
  pyb::enum_<FeatureType>(m, "FeatureType")
      .value("Planar", FeatureType::Planar)
      .value("Point", FeatureType::Point);

  pyb::class_<PoseSet>(m, "PoseSet", "Poses of scans: scan (K,) int32, stamp (K,) [s], pose (K, 4, 4) world_T_scan.")
      .def_property_readonly("scan", [](const PoseSet& p) { return to_array(p.scan); })
      .def_property_readonly("stamp", [](const PoseSet& p) { return to_array(p.stamp); })
      .def_property_readonly("pose", [](const PoseSet& p) { return to_array(p.pose); })
      .def_property_readonly("covariance", [](const PoseSet& p) { return covariance_array(p.covariance); },
                             "(K, 6, 6) pose covariances (zeros unless Config.compute_covariance); "
                             "order and frame as Estimator.current_covariance()")
      .def("__len__", [](const PoseSet& p) { return p.scan.size(); })
      .def("__repr__", [](const PoseSet& p) { return "form.PoseSet(" + std::to_string(p.scan.size()) + " poses)"; });

  pyb::class_<MapArrays>(m, "MapPoints",
                         "World-map keypoints: position (N, 3), scan (N,) int32, type (N,) int8 "
                         "(0 = planar, 1 = point; see form.FeatureType).")
      .def_property_readonly("position", [](const MapArrays& a) { return to_array(a.position); })
      .def_property_readonly("scan", [](const MapArrays& a) { return to_array(a.scan); })
      .def_property_readonly("type", [](const MapArrays& a) { return to_array(a.type); })
      .def("__len__", [](const MapArrays& a) { return a.scan.size(); })
      .def("__repr__", [](const MapArrays& a) { return "form.MapPoints(" + std::to_string(a.scan.size()) + " points)"; });

  pyb::class_<ScanStats>(m, "ScanStats", "What happened while registering one scan (times in ms).")
      .def_readonly("scan", &ScanStats::scan)
      .def_readonly("stamp", &ScanStats::stamp)
      .def_readonly("planar_features", &ScanStats::planar_features)
      .def_readonly("point_features", &ScanStats::point_features)
      .def_readonly("planar_matches", &ScanStats::planar_matches)
      .def_readonly("point_matches", &ScanStats::point_matches)
      .def_readonly("icp_iterations", &ScanStats::icp_iterations)
      .def_readonly("icp_cycles", &ScanStats::icp_cycles, "1 when the ICP loop stopped on returning to an earlier pose")
      .def_readonly("semilinear_lm_iterations", &ScanStats::semilinear_lm_iterations, "summed over the ICP loop")
      .def_readonly("full_lm_iterations", &ScanStats::full_lm_iterations)
      .def_readonly("window_size", &ScanStats::window_size)
      .def_readonly("keyscans", &ScanStats::keyscans)
      .def_readonly("map_points", &ScanStats::map_points)
      .def_readonly("ms_extract", &ScanStats::ms_extract)
      .def_readonly("ms_map", &ScanStats::ms_map)
      .def_readonly("ms_match", &ScanStats::ms_match)
      .def_readonly("ms_semilinear", &ScanStats::ms_semilinear)
      .def_readonly("ms_full", &ScanStats::ms_full)
      .def_readonly("ms_marginalize", &ScanStats::ms_marginalize)
      .def_readonly("ms_total", &ScanStats::ms_total)
      .def_readonly("ms_normals", &ScanStats::ms_normals, "normal estimation, part of ms_extract")
      .def_readonly("feature_fraction", &ScanStats::feature_fraction, "share of planar_feats_per_sector used (time budget)")
      .def_readonly("icp_budget_stop", &ScanStats::icp_budget_stop, "ICP stopped at the time budget's deadline")
      .def_readonly("late", &ScanStats::late, "ms_total exceeded time_budget_ms")
      .def_readonly("lm_budget_cap", &ScanStats::lm_budget_cap, "full solve limited to one LM iteration (time budget)")
      .def_readonly("lm_budget_stop", &ScanStats::lm_budget_stop, "full solve stopped at the time budget's deadline")
      .def_readonly("keyscan_budget_cap", &ScanStats::keyscan_budget_cap,
                    "keyscans the window could keep (time budget; 0: no cap)")
      .def_readonly("ms_covariance", &ScanStats::ms_covariance)
      .def_readonly("velocity_estimated", &ScanStats::velocity_estimated, "velocity estimated from the scan's distortion (estimate_scan_velocity, gate open)")
      .def_readonly("linked_sweeps", &ScanStats::linked_sweeps, "sweeps deskewed inside this scan's full solve (joint_deskew)")
      .def("to_dict", &stats_dict)
      .def("__repr__", [](const ScanStats& s) {
        return "form.ScanStats(scan=" + std::to_string(s.scan) + ", planar=" + std::to_string(s.planar_features) +
               ", point=" + std::to_string(s.point_features) + ", icp_iterations=" + std::to_string(s.icp_iterations) +
               ", window_size=" + std::to_string(s.window_size) + ")";
      });
}

// The estimator plus the grid size of the last registered scan (for Features.row_col).
struct PyEstimator {
  Estimator est;
  int rows = 0, cols = 0;
};

}  // namespace

void bind_estimator(pyb::module_& m) {
  bind_results(m);
  pyb::class_<PyEstimator>(m, "Estimator", "The FORM odometry pipeline. Estimator(config=form.Config()).")
      .def(pyb::init([](const Config& config) {
             validate(config);
             return PyEstimator{Estimator(config)};
           }),
           pyb::arg("config") = Config())
      .def(
          "register_scan",
          [](PyEstimator& e, pyb::object points, double stamp, pyb::object rings, pyb::object times, pyb::object columns,
             int rows, int cols, double rate_hz) {
            const Scan scan = to_scan(ScanInput{points, rings, times, columns, rows, cols, rate_hz});
            const Pose pose = e.est.register_scan(scan, stamp);
            e.rows = scan.rows;
            e.cols = scan.cols;
            return to_array(pose);
          },
          pyb::arg("points"), pyb::arg("stamp"), pyb::arg("rings") = pyb::none(), pyb::arg("times") = pyb::none(),
          pyb::arg("columns") = pyb::none(), pyb::arg("rows") = 0, pyb::arg("cols") = 0, pyb::arg("rate_hz") = 10.0,
          "Registers the next scan taken at `stamp` [s] (sweep start); returns its world pose as a 4x4 array.\n"
          "points: an organized (rows, cols, 3) array, a form.Scan, or (N, 3) with `rings` (and optional\n"
          "`columns`). times: per-point offsets from the sweep start [s]. Raises form.Error on bad input,\n"
          "leaving the estimator unchanged.")
      .def_property_readonly("current_pose", [](const PyEstimator& e) { return to_array(e.est.current_pose()); })
      .def(
          "current_covariance", [](const PyEstimator& e) { return covariance_array(e.est.current_covariance()); },
          "With Config.compute_covariance: the 6x6 marginal covariance of current_pose, of the right\n"
          "increment [rotation (rad) about the pose's own axes; position (m) in those axes].\n"
          "Raises form.Error when covariances are not computed.")
      .def(
          "relative_covariance", [](const PyEstimator& e, int scan) { return covariance_array(e.est.relative_covariance(scan)); },
          pyb::arg("scan"),
          "6x6 covariance of the current pose relative to window scan `scan` (same convention).")
      .def_property_readonly("last_stats", [](const PyEstimator& e) { return e.est.last_stats(); })
      .def_property_readonly("num_scans", [](const PyEstimator& e) { return e.est.num_scans(); })
      .def_property_readonly("config", [](const PyEstimator& e) { return e.est.config(); })
      .def("window_poses", [](const PyEstimator& e) { return pose_set(e.est.window_poses()); },
           "Current estimates of the scans in the window, oldest first.")
      .def("pop_smoothed", [](PyEstimator& e) { return pose_set(e.est.pop_smoothed()); },
           "Final (smoothed) poses of the scans that left the window since the last call.")
      .def("world_map", [](const PyEstimator& e) {
            MapArrays a;
            for (const MapPoint& p : e.est.world_map()) {
              a.position.push_back(p.position);
              a.scan.push_back(p.scan);
              a.type.push_back(static_cast<std::int8_t>(p.type));
            }
            return a;
          }, "The map keypoints of every window scan at its smoothed pose.")
      .def("last_features", [](const PyEstimator& e) { return FeaturesView{e.est.last_features(), e.rows, e.cols}; }, "Keypoints of the last scan, in its own frame.");
}

}  // namespace form::py
