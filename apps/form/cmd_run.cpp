// `form run PATH`: odometry on a recording, with outputs and an optional evaluation.
#include <fmt/core.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <limits>

#include "commands.hpp"
#include "form/error.hpp"
#include "form_eval/report.hpp"
#include "form_io/config_yaml.hpp"
#include "form_io/scan_source.hpp"
#include "run_pipeline.hpp"
#include "summary.hpp"

namespace form::cli {
namespace {

struct RunArgs {
  std::string path;
  std::string out = "form_out";
  std::string config_file;
  std::string format = "tum";
  std::string ground_truth;
  std::string gt_format = "auto";
  io::SourceOptions source;
  int start = 0;
  int max_scans = 0;
  int threads = -1;
  double budget_ms = std::numeric_limits<double>::quiet_NaN();  // NaN = not given
  double min_range = -1, max_range = -1;
  bool map = false;
  bool keypoints = false;
  bool covariance = false;
  bool quiet = false;
};

// Ctrl-C only raises a flag; the loop finishes the current scan and closes the files, and the
// command then exits with kInterruptedExit.
constexpr int kInterruptedExit = 130;
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

void run(const RunArgs& a) {
  Config config;
  if (!a.config_file.empty()) config = io::load_config(a.config_file);
  if (a.threads >= 0) config.num_threads = a.threads;
  if (!std::isnan(a.budget_ms)) config.time_budget_ms = a.budget_ms;  // validate() rejects < 0
  if (a.min_range >= 0) config.min_range = a.min_range;
  if (a.max_range >= 0) config.max_range = a.max_range;
  if (a.covariance) config.compute_covariance = true;
  validate(config);

  Outputs outputs;
  outputs.dir = a.out;
  outputs.format = io::parse_trajectory_format(a.format);
  outputs.map = a.map;
  outputs.keypoints = a.keypoints;

  std::unique_ptr<io::ScanSource> source = io::open_source(a.path, a.source);
  if (!a.quiet) fmt::print(stderr, "form: reading {}\n", source->description());
  // Skip to --start, then stop after --max-scans.
  int seen = 0, given = 0;
  for (; seen < a.start; ++seen) {
    try {
      if (!source->next()) throw Error(a.path + ": has only " + std::to_string(seen) + " scans, --start is " + std::to_string(a.start));
    } catch (const io::EmptyScan&) {  // skipped anyway
    }
  }
  std::optional<size_t> total = source->size_hint();
  if (total) total = *total > static_cast<size_t>(a.start) ? *total - static_cast<size_t>(a.start) : 0;
  if (a.max_scans > 0) total = total ? std::min(*total, static_cast<size_t>(a.max_scans)) : static_cast<size_t>(a.max_scans);
  FrameSource next = [&]() -> std::optional<io::Frame> {
    if (a.max_scans > 0 && given >= a.max_scans) return std::nullopt;
    ++given;
    return source->next();
  };

  g_stop.store(false);
  std::signal(SIGINT, on_sigint);
  RunResult result;
  try {
    result = run_odometry(next, total, config, outputs, a.quiet, "form run", &g_stop);
  } catch (...) {
    std::signal(SIGINT, SIG_DFL);
    throw;
  }
  std::signal(SIGINT, SIG_DFL);

  std::vector<std::string> lines = summary_lines(result, config);
  if (result.interrupted) lines.insert(lines.begin(), "interrupted by Ctrl-C: outputs hold the scans done so far");
  if (!a.ground_truth.empty() && result.scans > 0) {
    const io::Trajectory gt = a.gt_format == "auto"
                                  ? io::read_trajectory(a.ground_truth)
                                  : io::read_trajectory(a.ground_truth, io::parse_trajectory_format(a.gt_format));
    std::vector<eval::EvalReport> reports = {eval::evaluate("causal", gt, result.causal),
                                             eval::evaluate("smoothed", gt, result.smoothed)};
    // A copy beside the outputs, so `form report DIR` finds it.
    io::write_trajectory((std::filesystem::path(a.out) / "ground_truth.tum").string(), gt, io::TrajectoryFormat::Tum);
    lines.push_back("");
    lines.push_back(eval::to_table(reports));
  }
  lines.push_back(fmt::format("outputs in {}/", a.out));
  for (const std::string& l : lines) fmt::print("{}\n", l);
  // The shell convention for a run ended by SIGINT (128 + 2), so scripts can tell it from a full run.
  if (result.interrupted) throw CLI::RuntimeError(kInterruptedExit);
  if (result.scans == 0) throw Error(a.path + ": no scan could be registered");
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand("run", "Run FORM odometry on a recording (folder, bag or pcap)");
  sub->add_option("path", args->path, "KITTI/PCD/PLY folder, ROS 1 bag, ROS 2 bag, MCAP, or Velodyne/Ouster pcap")
      ->required();
  sub->add_option("-o,--out", args->out, "output folder")->capture_default_str();
  sub->add_option("-c,--config", args->config_file, "YAML config (see `form config`)");
  sub->add_option("--format", args->format, "trajectory format: tum, kitti or csv (evalio)")->capture_default_str();
  sub->add_option("--input-format", args->source.format,
                  "auto, kitti, pcd, ply, velodyne, ouster, rosbag, ros2, mcap")
      ->capture_default_str();
  sub->add_option("--topic", args->source.topic, "PointCloud2 topic of a bag (default: the only one)");
  sub->add_option("--metadata", args->source.metadata, "Ouster sensor JSON (default: beside the pcap)");
  sub->add_option("--rows", args->source.rows, "scanlines of the grid (default: inferred)");
  sub->add_option("--cols", args->source.cols, "columns of the grid (default: inferred)");
  sub->add_option("--rate", args->source.rate_hz, "sensor rate [Hz] (default: inferred, else 10)");
  sub->add_flag("--last-return", args->source.last_return, "dual-return sensors: use the last return");
  sub->add_option("--min-range", args->min_range, "ignore returns closer than this [m] (default 1)");
  sub->add_option("--max-range", args->max_range, "ignore returns farther than this [m] (default 100)");
  sub->add_option("--start", args->start, "skip this many scans first");
  sub->add_option("-n,--max-scans", args->max_scans, "stop after this many scans (0 = all)");
  sub->add_option("-j,--threads", args->threads,
                  "worker threads (0 = all cores; fewer than the cores leaves one to read the next scan meanwhile)");
  sub->add_option("--budget-ms", args->budget_ms,
                  "real-time budget per scan [ms]: later scans use fewer features and ICP iterations when over it "
                  "(0 = off, the default; results then depend on the machine)");
  sub->add_option("--ground-truth", args->ground_truth, "evaluate against this trajectory (TUM, KITTI or evalio CSV)");
  sub->add_option("--gt-format", args->gt_format, "auto, tum, kitti or csv")->capture_default_str();
  sub->add_flag("--map", args->map, "also write map.ply (map points with scan index and feature type)");
  sub->add_flag("--keypoints", args->keypoints, "also write keypoints.ply (the last scan's features)");
  sub->add_flag("--covariance", args->covariance,
                "also write poses_causal_cov.csv and poses_smoothed_cov.csv (pose covariances; see README)");
  sub->add_flag("-q,--quiet", args->quiet, "no progress output");
  sub->footer(
      "Examples:\n"
      "  form run recording.bag --topic /ouster/points -o out/\n"
      "  form run kitti/2011_09_26_drive_0005_sync/velodyne_points/data --rows 64 --cols 2048\n"
      "  form simulate -o sim/ && form run sim/ --ground-truth sim/ground_truth.tum -o run/ && form report run/\n"
      "Outputs: poses_causal.*, poses_smoothed.*, stats.csv, config.yaml [, map.ply, keypoints.ply, poses_*_cov.csv]");
  sub->callback([args] { run(*args); });
}

}  // namespace form::cli
