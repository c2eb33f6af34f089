// Plain-text tables of benchmark results and of the ratios between two result sets.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "summary.hpp"

namespace form::bench {
namespace {

struct Column {
  const char* header;
  const char* metric;
  int decimals;
};

// Time: Hz over the whole run, per-scan wall time, then the estimator's stage means.
const std::vector<Column> kTimeColumns = {
    {"Hz", "hz", 2},          {"med ms", "ms_median", 1}, {"p95 ms", "ms_p95", 1},   {"extract", "ms_extract", 1},
    {"normals", "ms_normals", 1}, {"map", "ms_map", 1},     {"match", "ms_match", 1},   {"semilin", "ms_semilinear", 1}, {"full", "ms_full", 1},
    {"marg", "ms_marginalize", 2}, {"other", "ms_other", 2}, {"icp it", "icp_iterations", 1}};

const std::vector<Column> kQualityColumns = {
    {"planar", "planar_features", 0},   {"point", "point_features", 0},   {"pl.match", "planar_matches", 0},
    {"pt.match", "point_matches", 0},   {"window", "window_size", 1},     {"RSS peak", "rss_peak_mib", 1},
    {"RSS d", "rss_delta_mib", 1},      {"input", "input_mib", 1},        {"RTE1 s", "rte1_smoothed_m", 3},
    {"RTE30 s", "rte30_smoothed_m", 3}, {"RTE1 c", "rte1_causal_m", 3},   {"RTE30 c", "rte30_causal_m", 3}};

// Ratios new / old: < 1 is better for times, memory and errors, > 1 for Hz.
const std::vector<Column> kCompareColumns = {
    {"Hz", "hz", 3},           {"med ms", "ms_median", 3},  {"p95 ms", "ms_p95", 3},      {"extract", "ms_extract", 3},
    {"normals", "ms_normals", 3}, {"map", "ms_map", 3},      {"match", "ms_match", 3},    {"semilin", "ms_semilinear", 3}, {"full", "ms_full", 3},
    {"marg", "ms_marginalize", 3}, {"features", "planar_features", 3}, {"matches", "planar_matches", 3},
    {"RSS d", "rss_delta_mib", 3}, {"RTE1 s", "rte1_smoothed_m", 3}, {"RTE30 s", "rte30_smoothed_m", 3}};

std::string cell(double v, int decimals, int width) {
  if (!std::isfinite(v)) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.{}f}", v, width, decimals);
}

int width_of(const Column& c) { return std::max(8, static_cast<int>(std::string(c.header).size()) + 1); }

std::string header(const std::vector<Column>& cols, int name_width) {
  std::string s = fmt::format("{:<{}} {:>3}", "dataset", name_width, "thr");
  for (const Column& c : cols) s += fmt::format(" {:>{}}", c.header, width_of(c));
  s += '\n';
  return s;
}

std::string row_name(const Result& r) { return r.variant.empty() ? r.dataset : r.dataset + " [" + r.variant + "]"; }

std::string table(const std::vector<Result>& results, const std::vector<Column>& cols) {
  int name_width = 7;
  for (const Result& r : results) name_width = std::max(name_width, static_cast<int>(row_name(r).size()));
  std::string s = header(cols, name_width);
  for (const Result& r : results) {
    s += fmt::format("{:<{}} {:>3}", row_name(r), name_width, r.threads);
    for (const Column& c : cols) s += fmt::format(" {}", cell(r.value(c.metric), c.decimals, width_of(c)));
    s += '\n';
  }
  return s;
}

}  // namespace

std::string results_table(const std::vector<Result>& results) {
  std::string s = "Time per scan [ms] (stages: mean per scan; Hz = scans / total register_scan time)\n";
  s += table(results, kTimeColumns);
  s += "\nFeatures and matches (mean per scan), memory [MiB], accuracy (RTE translation RMSE [m], "
       "s = smoothed, c = causal)\n";
  s += table(results, kQualityColumns);
  return s;
}

std::string variants_table(const std::vector<Result>& results) {
  const std::vector<Column> cols = {
      {"RTE1 s", "rte1_smoothed_m", 4}, {"RTE30 s", "rte30_smoothed_m", 4}, {"RTE1 c", "rte1_causal_m", 4},
      {"RTE30 c", "rte30_causal_m", 4}, {"ATE s", "ate_smoothed_m", 4},    {"ATE c", "ate_causal_m", 4},
      {"Hz", "hz", 2},                  {"mean ms", "ms_mean", 1},         {"med ms", "ms_median", 1},
      {"p95 ms", "ms_p95", 1},          {"late", "late_fraction", 2},      {"feat", "feature_fraction", 2}};
  // Ratios to the first variant: < 1 is better for errors and times, > 1 for Hz.
  const std::vector<Column> ratio_cols = {{"xRTE1 s", "rte1_smoothed_m", 3}, {"xRTE30 s", "rte30_smoothed_m", 3},
                                          {"xRTE1 c", "rte1_causal_m", 3},   {"xRTE30 c", "rte30_causal_m", 3},
                                          {"xATE s", "ate_smoothed_m", 3},   {"xHz", "hz", 3}};
  int dw = 7, vw = 7;
  for (const Result& r : results) {
    dw = std::max(dw, static_cast<int>(r.dataset.size()));
    vw = std::max(vw, static_cast<int>(r.variant.size()));
  }
  std::string s =
      "Variants (RTE translation RMSE and SE(3)-aligned ATE [m], s = smoothed, c = causal; late = share of scans "
      "over the budget, feat = mean planar feature fraction; x = ratio to the first variant)\n";
  s += fmt::format("{:<{}} {:<{}} {:>3}", "dataset", dw, "variant", vw, "thr");
  for (const Column& c : cols) s += fmt::format(" {:>{}}", c.header, width_of(c));
  for (const Column& c : ratio_cols) s += fmt::format(" {:>{}}", c.header, width_of(c));
  s += '\n';
  for (const Result& r : results) {
    const Result* first = nullptr;
    for (const Result& f : results) {
      if (f.dataset == r.dataset && f.threads == r.threads) {
        first = &f;
        break;
      }
    }
    s += fmt::format("{:<{}} {:<{}} {:>3}", r.dataset, dw, r.variant, vw, r.threads);
    for (const Column& c : cols) s += fmt::format(" {}", cell(r.value(c.metric), c.decimals, width_of(c)));
    for (const Column& c : ratio_cols) {
      const double a = r.value(c.metric), b = first->value(c.metric);
      s += fmt::format(" {}", cell(std::isfinite(a) && std::isfinite(b) && b != 0.0 ? a / b : NAN, c.decimals, width_of(c)));
    }
    s += '\n';
  }
  return s;
}

std::string compare_table(const std::vector<Result>& now, const std::vector<Result>& old,
                          const std::string& now_label, const std::string& old_label) {
  std::vector<Result> ratios;
  for (const Result& n : now) {
    for (const Result& o : old) {
      if (o.dataset != n.dataset || o.threads != n.threads || o.variant != n.variant) continue;
      Result r;
      r.dataset = n.dataset;
      r.variant = n.variant;
      r.threads = n.threads;
      for (const Column& c : kCompareColumns) {
        const double a = n.value(c.metric), b = o.value(c.metric);
        r.metrics.emplace_back(c.metric, (std::isfinite(a) && std::isfinite(b) && b != 0.0) ? a / b : NAN);
      }
      ratios.push_back(r);
    }
  }
  if (ratios.empty()) return fmt::format("No (dataset, threads) pair in common with {}\n", old_label);
  std::string s = fmt::format("Ratio {} / {} (Hz: > 1 is faster; times, memory, errors: < 1 is better)\n",
                              now_label, old_label);
  return s + table(ratios, kCompareColumns);
}

}  // namespace form::bench
