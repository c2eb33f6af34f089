// `form report RUN_DIR...`: one self-contained HTML page about one or more run folders
// (see form_eval/report_html.hpp).
#include <fmt/core.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "form/error.hpp"
#include "form_eval/report_html.hpp"

namespace form::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> runs;
  std::string ground_truth;
  std::string output = "report.html";
  std::string title = "FORM odometry report";
  std::string group_by = "parent";
  std::size_t max_map_points = 20000;
};

void run(const ReportArgs& a) {
  eval::ReportOptions options;
  options.title = a.title;
  options.group_by = eval::parse_group_by(a.group_by);
  std::vector<eval::RunFolder> runs;
  std::vector<eval::RunMetrics> metrics;
  for (const std::string& dir : a.runs) {
    runs.push_back(eval::load_run_folder(dir, a.ground_truth, a.max_map_points));
    metrics.push_back(eval::compute_metrics(runs.back()));
  }
  const std::string html = eval::render_report_html(runs, metrics, options);
  std::ofstream out(a.output, std::ios::binary);
  out << html;
  out.flush();
  if (!out) throw Error(a.output + ": cannot write");
  fmt::print("form report: {} run(s) -> {} ({:.0f} kB)\n", runs.size(), a.output, static_cast<double>(html.size()) / 1024.0);
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* sub = app.add_subcommand("report", "One self-contained HTML page with plots of one or more run folders");
  sub->add_option("runs", args->runs, "run folders written by `form run -o DIR` or `form demo -o DIR`")
      ->required()
      ->expected(1, -1);
  sub->add_option("-g,--ground-truth", args->ground_truth,
                  "ground truth for every run (TUM, KITTI or evalio CSV); default: each folder's ground_truth.*");
  sub->add_option("-o,--output", args->output, "HTML file to write")->capture_default_str();
  sub->add_option("--title", args->title, "page title")->capture_default_str();
  sub->add_option("--group-by", args->group_by,
                  "success-rate curves: one per parent folder (results/PIPELINE/SEQ), per folder name "
                  "(SEQ/VARIANT), or none")
      ->check(CLI::IsMember({"parent", "name", "none"}))
      ->capture_default_str();
  sub->add_option("--max-map-points", args->max_map_points, "map preview subsampled to this many points (0 = all)")
      ->capture_default_str();
  sub->footer(
      "The page has no external references (inline CSS, SVG and script): open it offline or mail it.\n"
      "Without ground truth the error plots are left out; without map.ply the map preview.\n\n"
      "Examples:\n"
      "  form simulate --duration 20 --out sim/ && form run sim/ -o run/ --map\n"
      "  form report run/ --ground-truth sim/ground_truth.tum -o run.html\n"
      "  form report results/form/* results/kiss/* -o all.html --title 'Newer College'\n"
      "  form demo -o demo/ && form report demo/* -o demo.html");
  sub->callback([args] { run(*args); });
}

}  // namespace form::cli
