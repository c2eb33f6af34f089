// `form eval`: RTE_j / ATE of estimated trajectories against a ground truth, computed the
// way evalio does (see form_eval/match.hpp and form_eval/metrics.hpp).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "form/error.hpp"
#include "form_eval/report.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::cli {
namespace {

struct EvalOptions {
  std::string ground_truth;
  std::vector<std::string> estimates;
  std::vector<double> windows = eval::kPaperWindows;
  std::string format = "table";
  std::string gt_format = "auto";
  std::string est_format = "auto";
  std::string times;
  std::size_t length = 0;
  double sensor_rate = 10.0;
  std::string output;
};

io::Trajectory load(const std::string& path, const std::string& format, const std::string& times) {
  if (format == "auto") {
    // A --times file only makes sense for KITTI poses.
    if (!times.empty()) return io::read_trajectory(path, io::TrajectoryFormat::Kitti, times);
    return io::read_trajectory(path);
  }
  return io::read_trajectory(path, io::parse_trajectory_format(format), times);
}

// Labels: file names, or the paths as given when two estimates share a file name.
std::vector<std::string> labels(const std::vector<std::string>& paths) {
  std::vector<std::string> names;
  for (const auto& p : paths) names.push_back(std::filesystem::path(p).filename().string());
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (std::count(names.begin(), names.end(), names[i]) > 1) return paths;
  }
  return names;
}

// Hz and the paper's status from an evalio CSV header (status, total_elapsed), if present.
void add_run_info(const std::string& path, const io::Trajectory& est, double sensor_rate, eval::EvalReport& r) {
  if (io::detect_trajectory_format(path) != io::TrajectoryFormat::EvalioCsv) return;
  std::map<std::string, std::string> meta;
  for (const auto& [key, value] : io::read_csv_metadata(path)) meta[key] = value;
  if (meta.count("total_elapsed") && meta["total_elapsed"] != "null") {
    try {
      const double elapsed = std::stod(meta["total_elapsed"]);
      if (elapsed > 0.0) r.hz = static_cast<double>(est.size()) / elapsed;  // evalio: len(traj) / total
    } catch (const std::exception&) {
      throw form::Error(path + ": bad total_elapsed '" + meta["total_elapsed"] + "' in the header");
    }
  }
  if (!meta.count("status") || r.rte.empty()) return;
  // Drift window: 30 m when evaluated, else the longest one.
  auto drift = std::max_element(r.rte.begin(), r.rte.end(),
                                [](const auto& a, const auto& b) { return a.window_m < b.window_m; });
  for (auto it = r.rte.begin(); it != r.rte.end(); ++it) {
    if (it->window_m == 30.0) drift = it;
  }
  r.status = eval::to_string(eval::classify(meta["status"] == "complete", drift->trans_rmse_m, r.hz, sensor_rate));
}

void run(const EvalOptions& o) {
  if (o.windows.empty()) throw form::Error("eval: --windows needs at least one window");
  for (double w : o.windows) {
    if (!(w > 0.0)) throw form::Error(fmt::format("eval: window {} m is not positive", w));
  }
  if (o.format != "table" && o.format != "csv" && o.format != "json") {
    throw form::Error("eval: --format must be table, csv or json, got '" + o.format + "'");
  }
  const io::Trajectory gt = load(o.ground_truth, o.gt_format, o.times);
  const std::vector<std::string> names = labels(o.estimates);

  std::vector<eval::EvalReport> reports;
  for (std::size_t i = 0; i < o.estimates.size(); ++i) {
    const std::string& path = o.estimates[i];
    const io::Trajectory est = load(path, o.est_format, "");
    eval::EvalReport r;
    try {
      r = eval::evaluate(names[i], gt, est, o.windows, o.length);
    } catch (const form::Error& e) {
      throw form::Error(path + ": " + e.what() + " (ground truth " + o.ground_truth + ")");
    }
    add_run_info(path, est, o.sensor_rate, r);
    // evalio has no time gate: say so when pairs are far apart in time.
    if (r.max_abs_dt > 0.1) {
      fmt::print(stderr, "form eval: note: {}: a matched pair is {:.3f} s apart (nearest stamp, no limit)\n", path,
                 r.max_abs_dt);
    }
    reports.push_back(std::move(r));
  }

  std::string text;
  if (o.format == "table") text = eval::to_table(reports);
  if (o.format == "csv") text = eval::to_csv(reports);
  if (o.format == "json") text = eval::to_json(reports);
  fmt::print("{}", text);
  if (!o.output.empty()) {
    std::ofstream out(o.output);
    out << text;
    out.flush();
    if (!out) throw form::Error(o.output + ": cannot write");
  }
}

}  // namespace

// Missing files are reported by the readers (one line, exit 1), so no ExistingFile checks.
void add_eval_command(CLI::App& app) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* sub = app.add_subcommand("eval", "Trajectory errors (RTE_j, ATE) against ground truth, as evalio computes them");
  sub->add_option("-g,--ground-truth", options->ground_truth, "Ground-truth trajectory (TUM, KITTI or evalio CSV)")
      ->required();
  sub->add_option("-e,--estimate", options->estimates, "Estimated trajectories (one or more)")
      ->required()
      ->expected(1, -1);
  sub->add_option("-w,--windows", options->windows, "RTE windows in metres, comma separated")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("-f,--format", options->format, "Output: table, csv or json")->capture_default_str();
  sub->add_option("--gt-format", options->gt_format, "Ground-truth format: auto, tum, kitti or csv")
      ->check(CLI::IsMember({"auto", "tum", "kitti", "csv", "evalio"}))
      ->capture_default_str();
  sub->add_option("--est-format", options->est_format, "Estimate format: auto, tum, kitti or csv")
      ->check(CLI::IsMember({"auto", "tum", "kitti", "csv", "evalio"}))
      ->capture_default_str();
  sub->add_option("--times", options->times, "Times file (one stamp a line) for KITTI ground truth");
  sub->add_option("-l,--length", options->length, "Use only the first N matched poses (evalio -l; 0 = all)")
      ->capture_default_str();
  sub->add_option("--sensor-rate", options->sensor_rate,
                  "LiDAR rate [Hz] for the ok/slow/failed status of evalio CSV runs (slow: Hz < rate - 0.5)")
      ->capture_default_str();
  sub->add_option("-o,--output", options->output, "Also write the output to this file");
  sub->footer(
      "Estimates are matched to ground truth by nearest stamp (no interpolation, no time limit) and\n"
      "aligned by making the first matched poses equal. RTE_j: RMS over windows of j metres of\n"
      "ground-truth path of the error (gt_i^-1 gt_e)^-1 (est_i^-1 est_e), in m and deg (windows\n"
      "ending where the previous one ended are skipped). ATE: RMS of gt_k^-1 est_k, after the\n"
      "first-pose alignment and after a least-squares SE(3) alignment (ATE_se3).\n\n"
      "Examples:\n"
      "  form eval -g gt.csv -e form.csv kiss.csv\n"
      "  form eval --ground-truth poses/00.txt --times sequences/00/times.txt --estimate out.tum\n"
      "  form eval -g ground_truth.tum -e run.tum --windows 1,10,30 --format json -o errors.json");
  sub->callback([options] { run(*options); });
}

}  // namespace form::cli
