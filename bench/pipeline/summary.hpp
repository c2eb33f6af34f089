#pragma once
// Figures of one benchmark run (dataset x threads), their JSON form, the result table,
// and the comparison of two result files (ratios new / old).
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "measure.hpp"

namespace form::bench {

// Metric names in a fixed order, with the value; NaN when not available (e.g. RTE
// without ground truth). Names are the JSON keys.
using Metrics = std::vector<std::pair<std::string, double>>;

struct Result {
  std::string dataset;
  std::string description;
  int threads = 1;
  std::string variant;  // empty without --variant
  Metrics metrics;
  std::vector<double> wall_ms;  // per scan
  double value(const std::string& name) const;  // NaN when absent
};

// `input_mib`: memory held by the loaded scans (0 when streamed).
Metrics summarize(const RunRecord& run, const io::Trajectory& ground_truth, double input_mib);

// p in [0, 1], linear interpolation between order statistics; NaN for an empty input.
double percentile(std::vector<double> values, double p);
// Median of values[begin, end) (clamped to the size).
double median_of(const std::vector<double>& values, size_t begin, size_t end);

nlohmann::json to_json(const Result& r);
Result result_from_json(const nlohmann::json& j);

// Document: {"schema", "label", "started_utc", "host", "config", "results": [...]}.
nlohmann::json make_document(const std::vector<Result>& results, const std::string& label,
                             const nlohmann::json& extra);
std::vector<Result> results_of(const nlohmann::json& doc);
nlohmann::json read_json_file(const std::string& path);  // throws form::Error
void write_json_file(const std::string& path, const nlohmann::json& doc);

// Two tables (time per stage; features, memory, accuracy) of the results.
std::string results_table(const std::vector<Result>& results);
// With variants: per dataset and threads, every variant's accuracy and speed, and its ratios
// to the first variant of the same dataset and threads.
std::string variants_table(const std::vector<Result>& results);
// Ratio new / old for the (dataset, threads) pairs found in both, key metrics as columns.
std::string compare_table(const std::vector<Result>& now, const std::vector<Result>& old,
                          const std::string& now_label, const std::string& old_label);

}  // namespace form::bench
