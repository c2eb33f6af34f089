// form.Config: every parameter of form::Config under its C++ (= evalio) name, with strict
// types, plus YAML load/save through the same code as the `form` command.
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "form/config.hpp"
#include "form_io/config_yaml.hpp"

namespace form::py {
namespace {

// The parameters, in the order of config.hpp. X(name)
#define FORM_CONFIG_FIELDS(X)                                                                                  \
  X(neighbor_points) X(num_sectors) X(planar_threshold) X(max_invalid_neighbor_pairs) X(planar_feats_per_sector) X(point_feats_per_sector)  \
  X(radius) X(min_points) X(upstream_point_selection) X(normal_search_columns) X(normal_adjacent_reach) X(deskew) X(estimate_scan_velocity) X(joint_deskew) X(sweep_curve_nodes) X(joint_deskew_sweeps) X(sweep_midpoint_scale) X(scan_velocity_gate_deg) X(scan_velocity_weak_ratio) X(scan_motion_history) X(min_range) \
  X(max_range) X(max_dist_matching) X(new_pose_threshold) X(max_num_rematches) X(disable_smoothing)            \
  X(feature_sigma) X(point_sigma) X(first_pose_sigma) X(prediction_sigma) X(prediction_sigma_deg)          \
  X(max_lm_iterations) X(velocity_prior_scale) X(robust_kernel) X(robust_scale) X(robust_scale_floor) X(robust_outlier_fraction) X(robust_weak_ratio) X(compute_covariance) X(calibrated_covariance) X(covariance_scale) X(drift_sigma) X(drift_sigma_deg) X(drift_turn_sigma) X(drift_turn_sigma_deg) X(drift_weak_sigma)                                            \
  X(max_num_keyscans)  \
  X(max_num_recent_scans)                                                                                    \
  X(max_steps_unused_keyscan) X(keyscan_match_ratio) X(min_dist_map) X(num_threads)           \
  X(time_budget_ms) X(time_budget_spread)

std::string type_name(const pyb::handle& v) { return pyb::str(pyb::type::of(v).attr("__name__")); }
bool is_bool(const pyb::handle& v) {
  return pyb::isinstance<pyb::bool_>(v) || type_name(v) == "bool_";  // numpy.bool_ too
}

// Strict conversions, so that `num_threads=1.5` or `deskew=1` is an error, not a silent cast.
void assign(int& field, const pyb::handle& v, const char* name) {
  if (is_bool(v) || !pyb::hasattr(v, "__index__")) {
    throw pyb::type_error(std::string("Config.") + name + ": expected int, got " + type_name(v));
  }
  const long long x = v.attr("__index__")().cast<long long>();
  if (x < -(1LL << 31) || x >= (1LL << 31)) throw pyb::value_error(std::string("Config.") + name + ": out of range");
  field = static_cast<int>(x);
}
void assign(double& field, const pyb::handle& v, const char* name) {
  if (is_bool(v) || !(pyb::isinstance<pyb::float_>(v) || pyb::isinstance<pyb::int_>(v) || pyb::hasattr(v, "__float__"))) {
    throw pyb::type_error(std::string("Config.") + name + ": expected float, got " + type_name(v));
  }
  field = v.attr("__float__")().cast<double>();
}
void assign(bool& field, const pyb::handle& v, const char* name) {
  if (!is_bool(v)) throw pyb::type_error(std::string("Config.") + name + ": expected bool, got " + type_name(v));
  field = pyb::bool_(pyb::reinterpret_borrow<pyb::object>(v));
}

// The kernel is a string in Python, as in YAML ("none", "huber", "cauchy", "geman_mcclure").
void assign(RobustKernel& field, const pyb::handle& v, const char* name) {
  if (!pyb::isinstance<pyb::str>(v)) throw pyb::type_error(std::string("Config.") + name + ": expected str, got " + type_name(v));
  field = parse_robust_kernel(v.cast<std::string>());
}
template <class T>
T to_py(const T& v) {
  return v;
}
std::string to_py(RobustKernel k) { return robust_kernel_name(k); }

std::vector<std::string> field_names() {
  std::vector<std::string> names;
#define FORM_NAME(f) names.push_back(#f);
  FORM_CONFIG_FIELDS(FORM_NAME)
#undef FORM_NAME
  return names;
}

void set_field(Config& c, const std::string& key, const pyb::handle& v) {
#define FORM_SET(f)                      \
  if (key == #f) return assign(c.f, v, #f);
  FORM_CONFIG_FIELDS(FORM_SET)
#undef FORM_SET
  throw pyb::type_error("Config: unknown parameter '" + key + "'");
}

pyb::dict to_dict(const Config& c) {
  pyb::dict d;
#define FORM_GET(f) d[#f] = to_py(c.f);
  FORM_CONFIG_FIELDS(FORM_GET)
#undef FORM_GET
  return d;
}

Config from_mapping(const pyb::handle& mapping, Config c = Config()) {
  for (const auto& [k, v] : mapping.cast<pyb::dict>()) {
    if (!pyb::isinstance<pyb::str>(k)) throw pyb::type_error("Config: parameter names must be strings");
    set_field(c, k.cast<std::string>(), v);
  }
  return c;
}

}  // namespace

void bind_config(pyb::module_& m) {
  pyb::class_<Config> cls(m, "Config",
                          "All FORM parameters (names as in evalio's FORM pipeline). "
                          "Config(**params); unknown names and wrong types raise TypeError.");
  cls.def(pyb::init([](const pyb::kwargs& kw) { return from_mapping(kw); }))
      .def_static("from_dict", [](const pyb::dict& d) { return from_mapping(d); }, pyb::arg("params"),
                  "Config from a {name: value} dict; unknown names raise TypeError.")
      .def("to_dict", &to_dict, "{name: value} of every parameter")
      .def("replace", [](const Config& c, const pyb::kwargs& kw) { return from_mapping(kw, c); },
           "A copy with the given parameters changed.")
      .def("validate", [](const Config& c) { validate(c); }, "Raises form.Error naming the first invalid parameter.")
      .def("to_yaml", [](const Config& c) { return io::config_to_yaml(c); }, "The config as the YAML `form config` writes.")
      .def_static("from_yaml", [](const std::string& text, const Config& base) { return io::config_from_yaml(text, "config", base); },
                  pyb::arg("text"), pyb::arg("base") = Config(), "Parses YAML text, starting from `base`.")
      .def_static("load", [](const pyb::object& path) {
            return io::load_config(pyb::module_::import("os").attr("fspath")(path).cast<std::string>());
          }, pyb::arg("path"), "Reads a YAML config file (form.Error naming the file and key on bad input).")
      .def("save", [](const Config& c, const pyb::object& path) {
            io::save_config(pyb::module_::import("os").attr("fspath")(path).cast<std::string>(), c);
          }, pyb::arg("path"))
      .def_static("parameter_names", &field_names, "Every parameter name, in config.hpp order.")
      .def("__eq__", [](const Config& a, const Config& b) { return to_dict(a).equal(to_dict(b)); }, pyb::is_operator())
      .def("__copy__", [](const Config& c) { return c; })
      .def("__deepcopy__", [](const Config& c, const pyb::dict&) { return c; }, pyb::arg("memo"))
      .def(pyb::pickle([](const Config& c) { return to_dict(c); }, [](const pyb::dict& d) { return from_mapping(d); }))
      .def("__repr__", [](const Config& c) {
        // Only the parameters that differ from the defaults, to stay readable.
        const pyb::dict defaults = to_dict(Config());
        std::string s = "form.Config(";
        bool first = true;
        for (const auto& [k, v] : to_dict(c)) {
          if (v.equal(defaults[k])) continue;
          s += (first ? "" : ", ") + k.cast<std::string>() + "=" + std::string(pyb::repr(v));
          first = false;
        }
        return s + ")";
      });
#define FORM_PROP(f)                                                                                  \
  cls.def_property(                                                                                   \
      #f, [](const Config& c) { return to_py(c.f); }, [](Config& c, const pyb::handle& v) { assign(c.f, v, #f); });
  FORM_CONFIG_FIELDS(FORM_PROP)
#undef FORM_PROP
}

}  // namespace form::py
