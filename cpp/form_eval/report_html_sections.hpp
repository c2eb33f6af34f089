#pragma once
// The report's sections, each an HTML fragment (used by report_html.cpp). Plot ids are
// fixed so tests and scripts can find them: traj-top-<i>, traj-side-<i>, rte-window,
// timing-<i>, features-<i>, map-<i>, success-rte1, success-rte30 (i = run index).
#include <string>
#include <vector>

#include "form_eval/report_html.hpp"

namespace form::eval {

std::string summary_table(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics);
std::string trajectory_plots(const RunFolder& run, const RunMetrics& metrics, std::size_t index);
// Empty when no run has ground truth.
std::string rte_window_plot(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics);
// Empty unless at least two runs have ground truth.
std::string success_plots(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics, GroupBy group_by);

std::string timing_plot(const RunFolder& run, const RunMetrics& metrics, std::size_t index);
std::string features_plot(const RunFolder& run, std::size_t index);
std::string map_plot(const RunFolder& run, std::size_t index);  // empty without a map

// "0.123" with `decimals` places, "-" for NaN.
std::string number_or_dash(double value, int decimals);

}  // namespace form::eval
