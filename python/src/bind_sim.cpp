// form.Simulator: the procedural LiDAR simulator, so Python users (and the tests) get scans
// with exact ground truth without any download.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "form_sim/simulator.hpp"

namespace form::py {

void bind_sim(pyb::module_& m) {
  using form::sim::SimScan;
  using form::sim::Simulator;
  pyb::class_<SimScan>(m, "SimScan", "A simulated scan: scan (form.Scan), stamp [s] (sweep start), pose (4x4 ground truth).")
      .def_readonly("scan", &SimScan::scan)
      .def_readonly("stamp", &SimScan::stamp)
      .def_property_readonly("pose", [](const SimScan& s) { return to_array(s.pose); })
      .def_property_readonly("points", [](const pyb::object& self) -> pyb::object { return self.attr("scan").attr("points"); })
      .def_property_readonly("times", [](const pyb::object& self) -> pyb::object { return self.attr("scan").attr("times"); })
      .def("__repr__", [](const SimScan& s) {
        return "form.SimScan(stamp=" + std::to_string(s.stamp) + ", " + std::to_string(s.scan.rows) + " x " +
               std::to_string(s.scan.cols) + ")";
      });

  pyb::class_<Simulator>(m, "Simulator",
                         "Simulator(scene='urban', sensor='hdl64', motion='car', duration=30.0, rate_hz=10.0, seed=1,\n"
                         "distortion=True, noise=True, cols=0, moving_objects=0, outlier_rate=-1.0,\n"
                         "clockwise=False, start_azimuth_deg=0.0): same options, same scans (as `form simulate`).\n"
                         "Index or iterate it for form.SimScan objects.")
      .def(pyb::init([](const std::string& scene, const std::string& sensor, const std::string& motion, double duration,
                        double rate_hz, std::uint64_t seed, bool distortion, bool noise, int cols, int moving_objects,
                        double outlier_rate, bool clockwise, double start_azimuth_deg) {
             sim::SimOptions o;
             o.scene = scene;
             o.sensor = sensor;
             o.motion = motion;
             o.duration = duration;
             o.rate_hz = rate_hz;
             o.seed = seed;
             o.distortion = distortion;
             o.noise = noise;
             o.cols = cols;
             o.moving_objects = moving_objects;
             o.outlier_rate = outlier_rate;
             o.clockwise = clockwise;
             o.start_azimuth_deg = start_azimuth_deg;
             return Simulator(o);
           }),
           pyb::arg("scene") = "urban", pyb::arg("sensor") = "hdl64", pyb::arg("motion") = "car",
           pyb::arg("duration") = 30.0, pyb::arg("rate_hz") = 10.0, pyb::arg("seed") = 1, pyb::arg("distortion") = true,
           pyb::arg("noise") = true, pyb::arg("cols") = 0, pyb::arg("moving_objects") = 0,
           pyb::arg("outlier_rate") = -1.0, pyb::arg("clockwise") = false, pyb::arg("start_azimuth_deg") = 0.0)
      .def_property_readonly("num_scans", &Simulator::num_scans)
      .def("__len__", &Simulator::num_scans)
      .def("scan", &Simulator::scan, pyb::arg("index"), pyb::call_guard<pyb::gil_scoped_release>())
      .def("__getitem__", [](const Simulator& s, long i) {
        const long n = s.num_scans();
        if (i < 0) i += n;
        if (i < 0 || i >= n) throw pyb::index_error("Simulator: scan index out of range");
        return s.scan(static_cast<int>(i));
      })
      .def("pose_at", [](const Simulator& s, double t) { return to_array(s.pose_at(t)); }, pyb::arg("t"),
           "Ground truth world_T_sensor at time t [s]")
      .def("ground_truth", [](const Simulator& s) {
        Trajectory t;
        const double rate = s.options().rate_hz;
        for (int i = 0; i < s.num_scans(); ++i) t.poses.push_back({i / rate, s.pose_at(i / rate)});
        return t;
      }, "Ground-truth poses at every sweep start (form.Trajectory)")
      .def_property_readonly("rows", [](const Simulator& s) { return s.sensor().rows; })
      .def_property_readonly("cols", [](const Simulator& s) { return s.sensor().cols; })
      .def_property_readonly("rate_hz", [](const Simulator& s) { return s.options().rate_hz; })
      .def_property_readonly("elevation_deg", [](const Simulator& s) { return s.sensor().elevation_deg; })
      .def_property_readonly("min_range", [](const Simulator& s) { return s.sensor().min_range; })
      .def_property_readonly("max_range", [](const Simulator& s) { return s.sensor().max_range; })
      .def("__repr__", [](const Simulator& s) {
        const sim::SimOptions& o = s.options();
        return "form.Simulator(" + o.scene + ", " + o.sensor + ", " + o.motion + ", " + std::to_string(s.num_scans()) + " scans)";
      });
  m.def("scene_names", &sim::scene_names);
  m.def("motion_names", &sim::motion_names);
  m.def("sensor_names", &sim::sensor_names);
}

}  // namespace form::py
