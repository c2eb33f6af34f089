#include "summary.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>

#include "form/error.hpp"
#include "form_eval/report.hpp"

namespace form::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<ScanStats>& stats, double (*get)(const ScanStats&)) {
  if (stats.empty()) return kNaN;
  double sum = 0.0;
  for (const ScanStats& s : stats) sum += get(s);
  return sum / static_cast<double>(stats.size());
}

double stage_sum(const ScanStats& s) {
  return s.ms_extract + s.ms_map + s.ms_match + s.ms_semilinear + s.ms_full + s.ms_marginalize;
}

// RTE_1 and RTE_30 translation RMSE [m] and the SE(3)-aligned ATE [m] of an estimate.
void add_accuracy(Metrics& m, const std::string& kind, const io::Trajectory& gt, const io::Trajectory& est) {
  double rte1 = kNaN, rte30 = kNaN, ate = kNaN;
  if (!gt.empty() && est.size() >= 2) {
    try {
      const eval::EvalReport r = eval::evaluate(kind, gt, est, eval::kPaperWindows);
      rte1 = r.rte[0].trans_rmse_m;
      rte30 = r.rte[1].trans_rmse_m;
      ate = r.ate_se3.trans_rmse_m;
    } catch (const form::Error&) {
      // No matched stamps: leave NaN.
    }
  }
  m.emplace_back("rte1_" + kind + "_m", rte1);
  m.emplace_back("rte30_" + kind + "_m", rte30);
  m.emplace_back("ate_" + kind + "_m", ate);
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

double Result::value(const std::string& name) const {
  for (const auto& [k, v] : metrics)
    if (k == name) return v;
  return kNaN;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double median_of(const std::vector<double>& values, size_t begin, size_t end) {
  end = std::min(end, values.size());
  if (begin >= end) return kNaN;
  return percentile(std::vector<double>(values.begin() + static_cast<long>(begin), values.begin() + static_cast<long>(end)),
                    0.5);
}

Metrics summarize(const RunRecord& run, const io::Trajectory& gt, double input_mib) {
  Metrics m;
  const auto& st = run.stats;
  const double total_ms = std::accumulate(run.wall_ms.begin(), run.wall_ms.end(), 0.0);
  m.emplace_back("scans", static_cast<double>(run.wall_ms.size()));
  m.emplace_back("skipped", static_cast<double>(run.skipped));
  m.emplace_back("hz", total_ms > 0 ? 1000.0 * static_cast<double>(run.wall_ms.size()) / total_ms : kNaN);
  m.emplace_back("ms_median", percentile(run.wall_ms, 0.5));
  m.emplace_back("ms_p95", percentile(run.wall_ms, 0.95));
  m.emplace_back("ms_max", percentile(run.wall_ms, 1.0));
  m.emplace_back("ms_mean", run.wall_ms.empty() ? kNaN : total_ms / static_cast<double>(run.wall_ms.size()));
  // Stage means add up to ms_mean (ms_other: prediction, deskewing, window bookkeeping).
  m.emplace_back("ms_extract", mean_of(st, [](const ScanStats& s) { return s.ms_extract; }));
  m.emplace_back("ms_normals", mean_of(st, [](const ScanStats& s) { return s.ms_normals; }));  // part of ms_extract
  m.emplace_back("ms_map", mean_of(st, [](const ScanStats& s) { return s.ms_map; }));
  m.emplace_back("ms_match", mean_of(st, [](const ScanStats& s) { return s.ms_match; }));
  m.emplace_back("ms_semilinear", mean_of(st, [](const ScanStats& s) { return s.ms_semilinear; }));
  m.emplace_back("ms_full", mean_of(st, [](const ScanStats& s) { return s.ms_full; }));
  m.emplace_back("ms_marginalize", mean_of(st, [](const ScanStats& s) { return s.ms_marginalize; }));
  double other = 0.0;
  for (size_t i = 0; i < st.size(); ++i) other += run.wall_ms[i] - stage_sum(st[i]);
  m.emplace_back("ms_other", st.empty() ? kNaN : other / static_cast<double>(st.size()));
  m.emplace_back("planar_features", mean_of(st, [](const ScanStats& s) { return double(s.planar_features); }));
  m.emplace_back("point_features", mean_of(st, [](const ScanStats& s) { return double(s.point_features); }));
  m.emplace_back("planar_matches", mean_of(st, [](const ScanStats& s) { return double(s.planar_matches); }));
  m.emplace_back("point_matches", mean_of(st, [](const ScanStats& s) { return double(s.point_matches); }));
  m.emplace_back("icp_iterations", mean_of(st, [](const ScanStats& s) { return double(s.icp_iterations); }));
  m.emplace_back("semilinear_lm_iterations", mean_of(st, [](const ScanStats& s) { return double(s.semilinear_lm_iterations); }));
  m.emplace_back("full_lm_iterations", mean_of(st, [](const ScanStats& s) { return double(s.full_lm_iterations); }));
  m.emplace_back("window_size", mean_of(st, [](const ScanStats& s) { return double(s.window_size); }));
  m.emplace_back("map_points", mean_of(st, [](const ScanStats& s) { return double(s.map_points); }));
  // Real-time budget (all 0 when it is off): shares of the scans.
  m.emplace_back("late_fraction", mean_of(st, [](const ScanStats& s) { return s.late ? 1.0 : 0.0; }));
  m.emplace_back("icp_budget_stop_fraction", mean_of(st, [](const ScanStats& s) { return s.icp_budget_stop ? 1.0 : 0.0; }));
  m.emplace_back("lm_budget_stop_fraction", mean_of(st, [](const ScanStats& s) { return s.lm_budget_stop ? 1.0 : 0.0; }));
  m.emplace_back("lm_budget_cap_fraction", mean_of(st, [](const ScanStats& s) { return s.lm_budget_cap ? 1.0 : 0.0; }));
  m.emplace_back("keyscan_budget_cap_fraction",
                 mean_of(st, [](const ScanStats& s) { return s.keyscan_budget_cap > 0 ? 1.0 : 0.0; }));
  m.emplace_back("feature_fraction", mean_of(st, [](const ScanStats& s) { return s.feature_fraction; }));
  m.emplace_back("rss_peak_mib", run.rss_peak_mib);
  m.emplace_back("rss_delta_mib", run.peak_reset ? run.rss_peak_mib - run.rss_before_mib : kNaN);
  m.emplace_back("rss_before_mib", run.rss_before_mib);
  m.emplace_back("input_mib", input_mib);
  m.emplace_back("maxrss_mib", run.maxrss_mib);
  add_accuracy(m, "smoothed", gt, run.smoothed);
  add_accuracy(m, "causal", gt, run.causal);
  return m;
}

nlohmann::json to_json(const Result& r) {
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [k, v] : r.metrics) metrics[k] = number(v);
  nlohmann::json wall = nlohmann::json::array();
  for (double v : r.wall_ms) wall.push_back(std::round(v * 1000.0) / 1000.0);
  nlohmann::json j = {{"dataset", r.dataset}, {"description", r.description}, {"threads", r.threads},
                      {"metrics", metrics},   {"wall_ms", wall}};
  if (!r.variant.empty()) j["variant"] = r.variant;
  return j;
}

Result result_from_json(const nlohmann::json& j) {
  Result r;
  r.dataset = j.at("dataset").get<std::string>();
  r.description = j.value("description", "");
  r.threads = j.at("threads").get<int>();
  r.variant = j.value("variant", "");
  for (const auto& [k, v] : j.at("metrics").items()) r.metrics.emplace_back(k, v.is_number() ? v.get<double>() : kNaN);
  if (j.contains("wall_ms"))
    for (const auto& v : j.at("wall_ms")) r.wall_ms.push_back(v.get<double>());
  return r;
}

nlohmann::json make_document(const std::vector<Result>& results, const std::string& label,
                             const nlohmann::json& extra) {
  nlohmann::json doc = extra;
  doc["schema"] = "form-pipeline-bench/1";
  doc["label"] = label;
  doc["results"] = nlohmann::json::array();
  for (const Result& r : results) doc["results"].push_back(to_json(r));
  return doc;
}

std::vector<Result> results_of(const nlohmann::json& doc) {
  std::vector<Result> out;
  if (!doc.contains("results")) return out;
  for (const auto& j : doc.at("results")) out.push_back(result_from_json(j));
  return out;
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw form::Error(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw form::Error(path + ": not a benchmark result (" + std::string(e.what()) + ")");
  }
}

void write_json_file(const std::string& path, const nlohmann::json& doc) {
  std::ofstream out(path);
  if (!out) throw form::Error(path + ": cannot write");
  out << doc.dump(1) << "\n";
  if (!out) throw form::Error(path + ": write failed");
}

}  // namespace form::bench
