// Readers (every format `form run` reads, as an iterator of frames), trajectories (TUM, KITTI,
// evalio CSV) and the format helpers.
#include <pybind11/stl.h>

#include <memory>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "form_io/scan_source.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::py {
namespace {

std::string fspath(const pyb::handle& path) { return pyb::module_::import("os").attr("fspath")(path).cast<std::string>(); }

io::TrajectoryFormat format_of(const std::string& name) { return io::parse_trajectory_format(name); }

void bind_trajectory(pyb::module_& m) {
  pyb::class_<Trajectory>(m, "Trajectory",
                          "Stamped poses. Trajectory(stamps (K,), poses (K, 4, 4)); stamps must strictly increase.")
      .def(pyb::init([](const pyb::object& stamps, const pyb::object& poses) {
             return Trajectory{to_trajectory(stamps, poses, "Trajectory")};
           }),
           pyb::arg("stamps"), pyb::arg("poses"))
      .def_property_readonly("stamps", [](const Trajectory& t) {
        pyb::array_t<double> out(static_cast<pyb::ssize_t>(t.poses.size()));
        for (size_t k = 0; k < t.poses.size(); ++k) out.mutable_data()[k] = t.poses[k].stamp;
        return out;
      }, "(K,) [s]")
      .def_property_readonly("poses", [](const Trajectory& t) {
        std::vector<Pose> X;
        for (const auto& p : t.poses) X.push_back(p.pose);
        return to_array(X);
      }, "(K, 4, 4) world_T_sensor")
      .def_property_readonly("positions", [](const Trajectory& t) {
        std::vector<Eigen::Vector3d> p;
        for (const auto& s : t.poses) p.push_back(s.pose.translation());
        return to_array(p);
      }, "(K, 3)")
      .def("save", [](const Trajectory& t, const pyb::object& path, const std::string& format) {
             io::write_trajectory(fspath(path), t.poses, format_of(format));
           }, pyb::arg("path"), pyb::arg("format") = "tum", "Writes TUM ('tum'), KITTI ('kitti') or evalio CSV ('csv').")
      .def("__len__", [](const Trajectory& t) { return t.poses.size(); })
      .def("__repr__", [](const Trajectory& t) {
        std::string s = "form.Trajectory(" + std::to_string(t.poses.size()) + " poses";
        if (!t.poses.empty()) s += ", " + io::format_stamp(t.poses.front().stamp) + " .. " + io::format_stamp(t.poses.back().stamp) + " s";
        return s + ")";
      });

  m.def("read_trajectory", [](const pyb::object& path, const std::optional<std::string>& format, const std::string& kitti_times) {
          const std::string p = fspath(path);
          return Trajectory{format ? io::read_trajectory(p, format_of(*format), kitti_times) : io::read_trajectory(p)};
        },
        pyb::arg("path"), pyb::arg("format") = pyb::none(), pyb::arg("kitti_times") = "",
        "Reads a TUM, KITTI or evalio CSV trajectory (format detected when None).");
  m.def("write_trajectory", [](const pyb::object& path, const pyb::object& trajectory, const std::string& format) {
          io::write_trajectory(fspath(path), to_trajectory(trajectory, "trajectory"), format_of(format));
        },
        pyb::arg("path"), pyb::arg("trajectory"), pyb::arg("format") = "tum",
        "Writes a form.Trajectory or (stamps, poses) pair as 'tum', 'kitti' or 'csv' (evalio).");
}

// A reader and the frames it yields.
struct Source {
  std::unique_ptr<io::ScanSource> source;
};

void bind_source(pyb::module_& m) {
  pyb::class_<io::Frame>(m, "Frame", "One scan of a recording: scan (form.Scan), stamp [s] (sweep start), index, origin.")
      .def_readonly("scan", &io::Frame::scan)
      .def_readonly("stamp", &io::Frame::stamp)
      .def_readonly("index", &io::Frame::index)
      .def_readonly("origin", &io::Frame::origin)
      .def_property_readonly("points", [](const pyb::object& self) -> pyb::object { return self.attr("scan").attr("points"); }, "scan.points")
      .def_property_readonly("times", [](const pyb::object& self) -> pyb::object { return self.attr("scan").attr("times"); }, "scan.times")
      .def_property_readonly("valid", [](const pyb::object& self) -> pyb::object { return self.attr("scan").attr("valid"); }, "scan.valid")
      .def("__repr__", [](const io::Frame& f) {
        return "form.Frame(index=" + std::to_string(f.index) + ", stamp=" + io::format_stamp(f.stamp) + ", " +
               std::to_string(f.scan.rows) + " x " + std::to_string(f.scan.cols) + ")";
      });

  pyb::class_<Source>(m, "ScanSource", "Iterator over the scans of a recording (see form.open_source).")
      .def("__iter__", [](pyb::object self) { return self; })
      .def("__next__", [](Source& s) {
        // A readable scan without any usable point is skipped with a warning, as `form run`
        // does; unreadable data still raises form.Error.
        while (true) {
          try {
            std::optional<io::Frame> f = s.source->next();
            if (!f) throw pyb::stop_iteration();
            return std::move(*f);
          } catch (const io::EmptyScan& e) {
            const std::string msg = "scan " + std::to_string(e.index) + " skipped: " + e.what();
            if (PyErr_WarnEx(PyExc_UserWarning, msg.c_str(), 1) != 0) throw pyb::error_already_set();
          }
        }
      })
      .def_property_readonly("description", [](const Source& s) { return s.source->description(); })
      .def_property_readonly("size_hint", [](const Source& s) { return s.source->size_hint(); },
                             "Number of scans when known up front, else None")
      .def("ground_truth", [](const Source& s) -> std::optional<Trajectory> {
        auto gt = s.source->ground_truth();
        if (!gt) return std::nullopt;
        Trajectory t;
        for (const auto& [stamp, pose] : *gt) t.poses.push_back({stamp, pose});
        return t;
      }, "Reference poses shipped with the data (form.Trajectory), or None")
      .def("__repr__", [](const Source& s) { return "form.ScanSource(" + s.source->description() + ")"; });

  m.def("open_source",
        [](const pyb::object& path, const std::string& format, const std::string& topic, const std::string& metadata,
           int rows, int cols, double rate_hz, bool last_return, double min_range, double max_range) {
          io::SourceOptions o;
          o.format = format;
          o.topic = topic;
          o.metadata = metadata;
          o.rows = rows;
          o.cols = cols;
          o.rate_hz = rate_hz;
          o.last_return = last_return;
          o.min_range = min_range;
          o.max_range = max_range;
          return Source{io::open_source(fspath(path), o)};
        },
        pyb::arg("path"), pyb::arg("format") = "auto", pyb::arg("topic") = "", pyb::arg("metadata") = "",
        pyb::arg("rows") = 0, pyb::arg("cols") = 0, pyb::arg("rate_hz") = 0.0, pyb::arg("last_return") = false,
        pyb::arg("min_range") = 0.0, pyb::arg("max_range") = 0.0,
        "Opens a recording as `form run` does: KITTI/PCD/PLY folder, ROS 1 bag, ROS 2 bag, MCAP, Velodyne or\n"
        "Ouster pcap (format 'auto' detects it). Iterate it for form.Frame objects.");
  m.def("detect_format", [](const pyb::object& path) { return io::detect_format(fspath(path)); }, pyb::arg("path"));
}

}  // namespace

void bind_io(pyb::module_& m) {
  bind_trajectory(m);
  bind_source(m);
}

}  // namespace form::py
