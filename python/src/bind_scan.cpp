// form.Scan (an organized grid, viewed as NumPy arrays without copying) and
// form.extract_features for inspecting the keypoints of one scan.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "features_view.hpp"
#include "form/features.hpp"

namespace form::py {
namespace {

// A read-only view into memory owned by `owner` (kept alive by the array).
template <typename T>
pyb::array view(const pyb::dtype& dtype, std::vector<pyb::ssize_t> shape, const T* data, const pyb::handle& owner) {
  std::vector<pyb::ssize_t> strides(shape.size());
  pyb::ssize_t s = dtype.itemsize();
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  pyb::array a(dtype, shape, strides, data, owner);
  a.attr("setflags")(pyb::arg("write") = false);
  return a;
}

ScanInput scan_input(pyb::object points, pyb::object rings, pyb::object times, pyb::object columns, int rows, int cols,
                     double rate_hz) {
  return ScanInput{std::move(points), std::move(rings), std::move(times), std::move(columns), rows, cols, rate_hz};
}

pyb::array_t<int> row_col(const std::vector<int>& index, int cols) {
  if (index.empty()) return pyb::array_t<int>(std::vector<pyb::ssize_t>{0, 2});
  if (cols <= 0) throw pyb::value_error("Features: no scan registered yet, the grid size is unknown");
  pyb::array_t<int> out({static_cast<pyb::ssize_t>(index.size()), pyb::ssize_t{2}});
  int* d = out.mutable_data();
  for (int i : index) {
    *d++ = i / cols;
    *d++ = i % cols;
  }
  return out;
}

void bind_features_view(pyb::module_& m) {
  pyb::class_<FeaturesView>(m, "Features", "Keypoints of one scan in its own (sensor) frame.")
      .def_property_readonly("planar_points", [](const FeaturesView& f) { return to_array(f.features.planar_points); }, "(P, 3)")
      .def_property_readonly("planar_normals", [](const FeaturesView& f) { return to_array(f.features.planar_normals); },
                             "(P, 3) unit normals, pointing towards the sensor")
      .def_property_readonly("point_points", [](const FeaturesView& f) { return to_array(f.features.point_points); }, "(Q, 3)")
      .def_property_readonly("planar_index", [](const FeaturesView& f) { return to_array(f.features.planar_index); },
                             "(P,) grid index row * cols + col")
      .def_property_readonly("point_index", [](const FeaturesView& f) { return to_array(f.features.point_index); }, "(Q,)")
      .def_property_readonly("planar_row_col", [](const FeaturesView& f) { return row_col(f.features.planar_index, f.cols); }, "(P, 2)")
      .def_property_readonly("point_row_col", [](const FeaturesView& f) { return row_col(f.features.point_index, f.cols); }, "(Q, 2)")
      .def_readonly("rows", &FeaturesView::rows)
      .def_readonly("cols", &FeaturesView::cols)
      .def("__len__", [](const FeaturesView& f) { return f.features.size(); })
      .def("__repr__", [](const FeaturesView& f) {
        return "form.Features(planar=" + std::to_string(f.features.planar_points.size()) +
               ", point=" + std::to_string(f.features.point_points.size()) + ")";
      });
}

}  // namespace

void bind_scan(pyb::module_& m) {
  pyb::class_<Scan>(m, "Scan",
                    "An organized scan: a rows x cols grid, row = scanline (0 = top), column = firing order.\n"
                    "Scan(points, rings=None, times=None, columns=None, rows=0, cols=0, rate_hz=10.0) takes an\n"
                    "organized (rows, cols, 3) array, or (N, 3) points with per-point rings (organized into a grid;\n"
                    "columns from `columns`, else from the azimuth). times: offsets from the sweep start [s].")
      .def(pyb::init([](pyb::object points, pyb::object rings, pyb::object times, pyb::object columns, int rows, int cols,
                        double rate_hz) { return to_scan(scan_input(points, rings, times, columns, rows, cols, rate_hz)); }),
           pyb::arg("points"), pyb::arg("rings") = pyb::none(), pyb::arg("times") = pyb::none(),
           pyb::arg("columns") = pyb::none(), pyb::arg("rows") = 0, pyb::arg("cols") = 0, pyb::arg("rate_hz") = 10.0)
      .def_readonly("rows", &Scan::rows)
      .def_readonly("cols", &Scan::cols)
      .def_property_readonly("shape", [](const Scan& s) { return pyb::make_tuple(s.rows, s.cols); })
      .def_property_readonly("points", [](const pyb::object& self) {
            const Scan& s = self.cast<const Scan&>();
            return view(pyb::dtype::of<float>(), {s.rows, s.cols, 3}, s.points.data()->data(), self);
          }, "(rows, cols, 3) float32, read-only view; invalid cells hold anything")
      .def_property_readonly("times", [](const pyb::object& self) -> pyb::object {
            const Scan& s = self.cast<const Scan&>();
            if (!s.has_times()) return pyb::none();
            return view(pyb::dtype::of<float>(), {s.rows, s.cols}, s.times.data(), self);
          }, "(rows, cols) float32 offsets from the sweep start [s], or None")
      .def_property_readonly("valid", [](const pyb::object& self) {
            const Scan& s = self.cast<const Scan&>();
            return view(pyb::dtype("bool"), {s.rows, s.cols}, s.valid.data(), self);
          }, "(rows, cols) bool, True where the cell holds a real return")
      .def_property_readonly("num_valid", [](const Scan& s) { return count_valid(s); })
      .def("__repr__", [](const Scan& s) {
        return "form.Scan(" + std::to_string(s.rows) + " x " + std::to_string(s.cols) + ", " +
               std::to_string(count_valid(s)) + " valid" + (s.has_times() ? ", with times)" : ")");
      });

  bind_features_view(m);
  m.def(
      "extract_features",
      [](pyb::object points, const Config& config, pyb::object rings, pyb::object times, pyb::object columns, int rows,
         int cols, double rate_hz) {
        const Scan scan = to_scan(scan_input(points, rings, times, columns, rows, cols, rate_hz));
        validate(config);
        return FeaturesView{extract_features(scan, config), scan.rows, scan.cols};
      },
      pyb::arg("points"), pyb::arg("config") = Config(), pyb::arg("rings") = pyb::none(), pyb::arg("times") = pyb::none(),
      pyb::arg("columns") = pyb::none(), pyb::arg("rows") = 0, pyb::arg("cols") = 0, pyb::arg("rate_hz") = 10.0,
      "Planar and point features of one scan (Sec. III-A), in the sensor frame. `points` as for form.Scan.");
}

}  // namespace form::py
