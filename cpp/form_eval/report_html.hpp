#pragma once
// `form report`: one self-contained HTML page (inline CSS, SVG and a small script; no
// network access) describing one or more run folders: summary table, trajectory top and
// side views against ground truth, RTE over window size, per-scan timing and feature
// counts, map preview and, across runs with ground truth, success-rate curves.
#include <string>
#include <vector>

#include "form_eval/report_html_metrics.hpp"
#include "form_eval/report_html_run.hpp"

namespace form::eval {

enum class GroupBy {
  Parent,  // runs under results/<pipeline>/<sequence>/: one curve per parent folder
  Name,    // runs under <sequence>/<variant>/ (form demo -o): one curve per folder name
  None,    // one curve over all runs
};
GroupBy parse_group_by(const std::string& text);  // "parent", "name", "none"; throws otherwise

struct ReportOptions {
  std::string title = "FORM odometry report";
  GroupBy group_by = GroupBy::Parent;
};

// `metrics[i]` belongs to `runs[i]`. Throws form::Error when the sizes differ or no run is given.
std::string render_report_html(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics,
                               const ReportOptions& options);

}  // namespace form::eval
