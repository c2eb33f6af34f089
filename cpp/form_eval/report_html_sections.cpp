#include "form_eval/report_html_sections.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "form_eval/svg_plot.hpp"

namespace form::eval {
namespace {

const char* kGtColor = "#222222";
const char* kSmoothedColor = "#1f77b4";
const char* kCausalColor = "#ff7f0e";

enum class View { Top, Side };

// x-y for the top view; distance along the trajectory's own path and z for the side view.
Series trajectory_series(const io::Trajectory& t, const std::string& name, const std::string& color, View view,
                         SeriesStyle style = SeriesStyle::Line) {
  Series s;
  s.name = name;
  s.color = color;
  s.style = style;
  const std::vector<double> d = view == View::Side ? path_distance(t) : std::vector<double>{};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d p = t[i].pose.translation();
    s.x.push_back(view == View::Top ? p.x() : d[i]);
    s.y.push_back(view == View::Top ? p.y() : p.z());
  }
  return s;
}

std::string rte_cell(const std::optional<TrajectoryErrors>& e, bool drift) {
  if (!e) return "<td>-</td><td>-</td>";
  const RteResult& r = drift ? e->rte30 : e->rte1;
  return fmt::format("<td>{}</td><td>{}</td>", number_or_dash(r.trans_rmse_m, 3), number_or_dash(r.rot_rmse_deg, 2));
}

// The label of a run's success-curve group.
std::string group_of(const RunFolder& run, GroupBy group_by) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(run.dir).lexically_normal();
  const fs::path folder = dir.filename().empty() ? dir.parent_path() : dir;
  if (group_by == GroupBy::Name) return folder.filename().string();
  if (group_by == GroupBy::Parent) return folder.parent_path().filename().string();
  return "all runs";
}

std::string success_plot(const std::map<std::string, std::vector<const RunMetrics*>>& groups, bool drift,
                         const std::string& id) {
  auto value = [drift](const std::optional<TrajectoryErrors>& e) {
    return (drift ? e->rte30 : e->rte1).trans_rmse_m;
  };
  double x_max = 0.0;
  for (const auto& [name, runs] : groups) {
    for (const RunMetrics* m : runs) {
      for (double v : {value(m->causal), value(m->smoothed)}) {
        if (std::isfinite(v)) x_max = std::max(x_max, v);
      }
    }
  }
  x_max = x_max > 0.0 ? 1.1 * x_max : 1.0;
  PlotSpec plot;
  plot.id = id;
  plot.title = drift ? "Success rate over RTE_30 threshold" : "Success rate over RTE_1 threshold";
  plot.x_label = drift ? "RTE_30 threshold [m]" : "RTE_1 threshold [m]";
  plot.y_label = "share of runs below threshold [%]";
  plot.x_range = AxisRange{0.0, x_max};
  plot.width = 680;
  plot.legend_outside = true;
  plot.y_range = AxisRange{0.0, 105.0};
  std::size_t k = 0;
  for (const auto& [name, runs] : groups) {
    std::vector<double> smoothed, causal;
    for (const RunMetrics* m : runs) {
      smoothed.push_back(value(m->smoothed));
      causal.push_back(value(m->causal));
    }
    const std::string label = fmt::format("{} ({} run{})", name, runs.size(), runs.size() == 1 ? "" : "s");
    for (int which = 0; which < 2; ++which) {
      const Curve c = success_curve(which == 0 ? smoothed : causal, x_max);
      Series s;
      s.name = label + (which == 0 ? " smoothed" : " causal");
      s.color = palette_color(k);
      s.style = which == 0 ? SeriesStyle::Line : SeriesStyle::Dashed;
      s.width = 2.0;
      s.x = c.x;
      for (double y : c.y) s.y.push_back(100.0 * y);
      plot.series.push_back(std::move(s));
    }
    ++k;
  }
  return render_svg(plot);
}

}  // namespace

std::string number_or_dash(double value, int decimals) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : std::string("-");
}

std::string summary_table(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics) {
  std::string out =
      "<table class=\"summary\"><thead><tr><th rowspan=\"2\">run</th><th rowspan=\"2\">scans</th>"
      "<th rowspan=\"2\">duration [s]</th><th rowspan=\"2\">path [m]</th><th rowspan=\"2\">Hz</th>"
      "<th rowspan=\"2\">planar / scan</th><th rowspan=\"2\">point / scan</th><th rowspan=\"2\">map points</th>"
      "<th colspan=\"2\">RTE_1 smoothed</th><th colspan=\"2\">RTE_1 causal</th>"
      "<th colspan=\"2\">RTE_30 smoothed</th><th colspan=\"2\">RTE_30 causal</th></tr><tr>";
  for (int i = 0; i < 4; ++i) out += "<th>[m]</th><th>[deg]</th>";
  out += "</tr></thead><tbody>";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunFolder& r = runs[i];
    const RunMetrics& m = metrics[i];
    out += fmt::format("<tr><td title=\"{}\">{}</td><td>{}</td><td>{:.1f}</td><td>{:.1f}</td><td>{}</td>"
                       "<td>{:.0f}</td><td>{:.0f}</td><td>{}</td>",
                       xml_escape(r.dir), xml_escape(r.name), m.scans, m.duration_s, m.path_m,
                       m.hz > 0 ? fmt::format("{:.1f}", m.hz) : "-", m.planar_per_scan, m.point_per_scan,
                       r.map_points_total > 0 ? std::to_string(r.map_points_total) : "-");
    out += rte_cell(m.smoothed, false) + rte_cell(m.causal, false) + rte_cell(m.smoothed, true) +
           rte_cell(m.causal, true) + "</tr>";
  }
  out += "</tbody></table>";
  return out;
}

std::string trajectory_plots(const RunFolder& run, const RunMetrics& metrics, std::size_t index) {
  std::string out;
  for (View view : {View::Top, View::Side}) {
    PlotSpec plot;
    plot.id = fmt::format("traj-{}-{}", view == View::Top ? "top" : "side", index);
    plot.title = fmt::format("{}: {}", run.name, view == View::Top ? "top view" : "side view");
    plot.x_label = view == View::Top ? "x [m]" : "distance along path [m]";
    plot.y_label = view == View::Top ? "y [m]" : "z [m]";
    plot.equal_aspect = view == View::Top;
    plot.height = view == View::Top ? 280 : 360;
    if (view == View::Top) plot.max_height = 560;
    if (run.ground_truth) {
      // Estimates moved into the ground-truth frame (first matched poses equal).
      Series gt = trajectory_series(*run.ground_truth, "ground truth", kGtColor, view);
      gt.width = 2.5;
      plot.series.push_back(std::move(gt));
      plot.series.push_back(trajectory_series(metrics.causal->est_in_gt, "causal", kCausalColor, view, SeriesStyle::Dashed));
      plot.series.push_back(trajectory_series(metrics.smoothed->est_in_gt, "smoothed", kSmoothedColor, view));
    } else {
      plot.series.push_back(trajectory_series(run.causal, "causal", kCausalColor, view, SeriesStyle::Dashed));
      plot.series.push_back(trajectory_series(run.smoothed, "smoothed", kSmoothedColor, view));
    }
    out += render_svg(plot);
  }
  return out;
}

std::string rte_window_plot(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics) {
  PlotSpec plot;
  plot.id = "rte-window";
  plot.title = "RTE over window size";
  plot.x_label = "window j [m]";
  plot.y_label = "RTE_j translation [m]";
  plot.log_x = true;
  plot.legend_outside = true;
  plot.width = 820;
  plot.height = 400;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const auto* e : {&metrics[i].smoothed, &metrics[i].causal}) {
      if (!*e) continue;
      Series s;
      const bool smoothed = e == &metrics[i].smoothed;
      s.name = runs[i].name + (smoothed ? " smoothed" : " causal");
      s.color = palette_color(i);
      s.style = smoothed ? SeriesStyle::Line : SeriesStyle::Dashed;
      s.markers = true;
      s.width = 1.8;
      for (const RteResult& r : (*e)->rte) {
        s.x.push_back(r.window_m);
        s.y.push_back(r.trans_rmse_m);
      }
      plot.series.push_back(std::move(s));
    }
  }
  return plot.series.empty() ? std::string() : render_svg(plot);
}

std::string success_plots(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics, GroupBy group_by) {
  std::map<std::string, std::vector<const RunMetrics*>> groups;
  std::size_t with_gt = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!metrics[i].smoothed) continue;
    groups[group_of(runs[i], group_by)].push_back(&metrics[i]);
    ++with_gt;
  }
  if (with_gt < 2) return "";
  return success_plot(groups, false, "success-rte1") + success_plot(groups, true, "success-rte30");
}

}  // namespace form::eval
