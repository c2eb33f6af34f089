// `form demo`: the main job on a built-in default. Simulates a sequence with exact ground
// truth, runs FORM and its ablations on it, and prints RTE_1, RTE_30 and Hz side by side.
#include <fmt/core.h>

#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "form/error.hpp"
#include "form_eval/report.hpp"
#include "form_io/config_yaml.hpp"
#include "form_sim/simulator.hpp"
#include "run_pipeline.hpp"

namespace form::cli {
namespace {

struct DemoArgs {
  sim::SimOptions sim;
  std::string config_file;
  std::string ablations = "filtered";
  std::string out;
  int threads = 0;
  bool quiet = false;
};

struct Variant {
  std::string name;
  Config config;
};

std::vector<Variant> variants(const Config& base, const std::string& which) {
  std::vector<Variant> out = {{"FORM", base}};
  Config filtered = base;
  filtered.disable_smoothing = true;
  Config planar = base;
  planar.point_feats_per_sector = 0;
  if (which == "filtered" || which == "all") out.push_back({"FORM filtered", filtered});
  if (which == "planar" || which == "all") out.push_back({"FORM planar-only", planar});
  if (which != "none" && which != "filtered" && which != "planar" && which != "all") {
    throw Error("--ablations must be none, filtered, planar or all, got '" + which + "'");
  }
  return out;
}

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("-"); }

void run(const DemoArgs& a) {
  Config base;
  if (!a.config_file.empty()) base = io::load_config(a.config_file);
  base.num_threads = a.threads;
  const sim::Simulator sim(a.sim);
  const sim::SensorModel& sensor = sim.sensor();
  const int n = sim.num_scans();
  fmt::print("form demo: {} scene, {} ({} x {}), {} motion, {:.0f} s at {} Hz ({} scans), seed {}\n", a.sim.scene,
             sensor.name, sensor.rows, sensor.cols, a.sim.motion, a.sim.duration, a.sim.rate_hz, n, a.sim.seed);
  std::fflush(stdout);
  io::Trajectory gt;
  for (int i = 0; i < n; ++i) gt.push_back({static_cast<double>(i) / a.sim.rate_hz, sim.pose_at(i / a.sim.rate_hz)});

  struct Row {
    std::string name;
    eval::EvalReport report;
    double hz;
    double planar, point;
  };
  std::vector<Row> rows;
  for (const Variant& v : variants(base, a.ablations)) {
    int i = 0;
    FrameSource next = [&]() -> std::optional<io::Frame> {
      if (i >= n) return std::nullopt;
      sim::SimScan s = sim.scan(i);
      io::Frame f{std::move(s.scan), s.stamp, i, "simulated scan " + std::to_string(i)};
      ++i;
      return f;
    };
    Outputs outputs;
    if (!a.out.empty()) outputs.dir = a.out + "/" + (v.name == "FORM" ? "form" : v.name.substr(5));
    const RunResult r = run_odometry(next, static_cast<size_t>(n), v.config, outputs, a.quiet, v.name);
    if (!outputs.dir.empty()) io::write_trajectory(outputs.dir + "/ground_truth.tum", gt, io::TrajectoryFormat::Tum);
    if (r.scans == 0) throw Error("demo: no scan could be registered");
    rows.push_back({v.name, eval::evaluate(v.name, gt, v.config.disable_smoothing ? r.causal : r.smoothed), r.hz(),
                    r.planar_per_scan, r.point_per_scan});
    // The causal trajectory of FORM too: what a live robot would see.
    if (!v.config.disable_smoothing) {
      rows.push_back({v.name + " (causal)", eval::evaluate(v.name, gt, r.causal), r.hz(), r.planar_per_scan,
                      r.point_per_scan});
    }
  }
  fmt::print("\n{:<24} {:>10} {:>11} {:>11} {:>12} {:>7} {:>14}\n", "", "RTE_1 [m]", "RTE_1 [deg]", "RTE_30 [m]",
             "RTE_30 [deg]", "Hz", "features/scan");
  for (const Row& r : rows) {
    const eval::RteResult& r1 = r.report.rte[0];
    const eval::RteResult& r30 = r.report.rte[1];
    fmt::print("{:<24} {:>10} {:>11} {:>11} {:>12} {:>7.1f} {:>8.0f} + {:<5.0f}\n", r.name, cell(r1.trans_rmse_m),
               cell(r1.rot_rmse_deg), cell(r30.trans_rmse_m), cell(r30.rot_rmse_deg), r.hz, r.planar, r.point);
  }
  fmt::print(
      "\nRTE_j: RMS over all windows of j metres of the relative-pose translation (m) and rotation (deg) error;\n"
      "FORM rows use the smoothed trajectory (final pose of each scan), '(causal)' the pose when its scan arrived.\n"
      "Hz excludes simulation time.\n");
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  args->sim.duration = 20.0;
  CLI::App* sub = app.add_subcommand("demo", "Simulate a sequence, run FORM and its ablations, print the errors");
  sub->add_option("--scene", args->sim.scene, "urban, campus, forest or corridor")->capture_default_str();
  sub->add_option("--sensor", args->sim.sensor, "vlp16, hdl64, os1-64, os0-128 or pandarxt32")->capture_default_str();
  sub->add_option("--motion", args->sim.motion, "car, handheld or atv")->capture_default_str();
  sub->add_option("--duration", args->sim.duration, "length [s]")->capture_default_str();
  sub->add_option("--rate", args->sim.rate_hz, "sensor rate [Hz]")->capture_default_str();
  sub->add_option("--cols", args->sim.cols, "columns per sweep (0 = the sensor's default)");
  sub->add_option("--seed", args->sim.seed, "scene and noise seed")->capture_default_str();
  sub->add_flag("--distortion,!--no-distortion", args->sim.distortion, "motion distortion within a sweep (default on)");
  sub->add_option("--ablations", args->ablations, "none, filtered, planar or all")->capture_default_str();
  sub->add_option("-c,--config", args->config_file, "YAML config for FORM (see `form config`)");
  sub->add_option("-o,--out", args->out, "also write each run's outputs under this folder");
  sub->add_option("-j,--threads", args->threads, "worker threads (0 = all cores)");
  sub->add_flag("-q,--quiet", args->quiet, "no progress output");
  sub->footer(
      "Examples:\n"
      "  form demo\n"
      "  form demo --scene forest --sensor vlp16 --motion atv --duration 30\n"
      "  form demo --ablations all -o demo_out/ && form report demo_out/*");
  sub->callback([args] { run(*args); });
}

}  // namespace form::cli
