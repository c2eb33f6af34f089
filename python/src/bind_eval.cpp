// Metrics as evalio computes them: matching + first-pose alignment, RTE over distance
// windows, ATE. Trajectories are form.Trajectory objects, (stamps, poses) pairs or paths.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "form_eval/match.hpp"
#include "form_eval/metrics.hpp"
#include "form_eval/report.hpp"

namespace form::py {
namespace {

std::string num(double x) { return pyb::repr(pyb::float_(x)); }

}  // namespace

void bind_eval(pyb::module_& m) {
  using namespace form::eval;
  pyb::class_<Aligned>(m, "Aligned", "Matched pairs (evalio's stats.align); est already aligned to gt.")
      .def_property_readonly("gt", [](const Aligned& a) { return to_array(a.gt); }, "(K, 4, 4)")
      .def_property_readonly("est", [](const Aligned& a) { return to_array(a.est); }, "(K, 4, 4)")
      .def_property_readonly("stamps", [](const Aligned& a) { return to_array(a.stamps); }, "(K,) ground-truth stamps")
      .def_property_readonly("est_stamps", [](const Aligned& a) { return to_array(a.est_stamps); }, "(K,)")
      .def_readonly("max_abs_dt", &Aligned::max_abs_dt)
      .def("__len__", &Aligned::size)
      .def("__repr__", [](const Aligned& a) { return "form.Aligned(" + std::to_string(a.size()) + " pairs)"; });

  pyb::class_<RteResult>(m, "RteResult")
      .def_readonly("window_m", &RteResult::window_m)
      .def_readonly("trans_rmse_m", &RteResult::trans_rmse_m)
      .def_readonly("rot_rmse_deg", &RteResult::rot_rmse_deg)
      .def_readonly("num_windows", &RteResult::num_windows)
      .def("__repr__", [](const RteResult& r) {
        return "form.RteResult(window_m=" + num(r.window_m) + ", trans_rmse_m=" + num(r.trans_rmse_m) +
               ", rot_rmse_deg=" + num(r.rot_rmse_deg) + ", num_windows=" + std::to_string(r.num_windows) + ")";
      });
  pyb::class_<AteResult>(m, "AteResult")
      .def_readonly("trans_rmse_m", &AteResult::trans_rmse_m)
      .def_readonly("rot_rmse_deg", &AteResult::rot_rmse_deg)
      .def("__repr__", [](const AteResult& r) {
        return "form.AteResult(trans_rmse_m=" + num(r.trans_rmse_m) + ", rot_rmse_deg=" + num(r.rot_rmse_deg) + ")";
      });
  pyb::class_<EvalReport>(m, "EvalReport", "All metrics of one estimate against one ground truth.")
      .def_readonly("name", &EvalReport::name)
      .def_readonly("num_poses", &EvalReport::num_poses)
      .def_readonly("num_matched", &EvalReport::num_matched)
      .def_readonly("max_abs_dt", &EvalReport::max_abs_dt)
      .def_readonly("rte", &EvalReport::rte)
      .def_readonly("ate_first", &EvalReport::ate_first)
      .def_readonly("ate_se3", &EvalReport::ate_se3)
      .def("table", [](const EvalReport& r) { return to_table({r}); }, "As `form eval` prints it")
      .def("to_json", [](const EvalReport& r) { return to_json({r}); })
      .def("__repr__", [](const EvalReport& r) {
        return "form.EvalReport(" + r.name + ", " + std::to_string(r.num_matched) + " matched)";
      });

  m.def("align", [](const pyb::object& gt, const pyb::object& est) {
          return match_and_align(to_trajectory(gt, "gt"), to_trajectory(est, "est"));
        },
        pyb::arg("gt"), pyb::arg("est"), "Pairs the poses by stamp and aligns est to gt at the first pair (evalio).");
  m.def("rte", [](const pyb::object& gt, const pyb::object& est, double window_m) {
          return rte(match_and_align(to_trajectory(gt, "gt"), to_trajectory(est, "est")), window_m);
        },
        pyb::arg("gt"), pyb::arg("est"), pyb::arg("window_m") = 30.0,
        "RTE over a distance window [m]: RMS translation [m] and rotation [deg] error (evalio / FORM paper).");
  m.def("ate", [](const pyb::object& gt, const pyb::object& est, const std::string& alignment) {
          const Aligned a = match_and_align(to_trajectory(gt, "gt"), to_trajectory(est, "est"));
          if (alignment == "first") return ate_first_pose(a);
          if (alignment == "se3") return ate_se3_aligned(a);
          throw pyb::value_error("ate: alignment must be 'first' (evalio) or 'se3', got '" + alignment + "'");
        },
        pyb::arg("gt"), pyb::arg("est"), pyb::arg("alignment") = "first",
        "ATE: RMS pose error after aligning the first pair ('first', evalio) or a least-squares SE(3) fit ('se3').");
  m.def("evaluate", [](const pyb::object& gt, const pyb::object& est, const std::vector<double>& windows_m,
                       std::size_t max_pairs, const std::string& name) {
          return evaluate(name, to_trajectory(gt, "gt"), to_trajectory(est, "est"), windows_m, max_pairs);
        },
        pyb::arg("gt"), pyb::arg("est"), pyb::arg("windows_m") = kPaperWindows, pyb::arg("max_pairs") = 0,
        pyb::arg("name") = "estimate", "RTE for every window and both ATEs, as `form eval`.");
  m.def("pose_error", [](const pyb::object& a, const pyb::object& b) {
          const PoseError e = pose_error(to_pose(a, "a"), to_pose(b, "b"));
          return pyb::make_tuple(e.trans_m, e.rot_deg);
        },
        pyb::arg("a"), pyb::arg("b"), "(translation [m], rotation [deg]) of a^-1 b.");
}

}  // namespace form::py
