// Per-scan plots of one run (from stats.csv) and its map preview (from map.ply).
#include <fmt/core.h>

#include "form_eval/report_html_sections.hpp"
#include "form_eval/svg_plot.hpp"

namespace form::eval {
namespace {

const std::vector<double>& column(const RunFolder& run, const std::string& name) {
  return run.stats.at(name);  // read_stats_csv guarantees the kStatsColumns
}

}  // namespace

std::string timing_plot(const RunFolder& run, const RunMetrics& metrics, std::size_t index) {
  // Stages in pipeline order, stacked bottom to top.
  const std::vector<std::pair<std::string, std::string>> stages = {
      {"ms_extract", "features"},     {"ms_map", "map"},       {"ms_match", "ICP match"},
      {"ms_semilinear", "semilinear"}, {"ms_full", "full opt."}, {"ms_marginalize", "marginalize"}};
  PlotSpec plot;
  plot.id = fmt::format("timing-{}", index);
  plot.title = fmt::format("{}: time per scan", run.name);
  plot.x_label = "scan";
  plot.y_label = "time [ms]";
  plot.width = 680;
  plot.legend_outside = true;
  const std::vector<double>& x = column(run, "scan");
  std::vector<double> base(x.size(), 0.0);
  // Runs that record ms_normals (part of ms_extract) show it as its own band.
  const auto normals = run.stats.find("ms_normals");
  const bool split = normals != run.stats.end() && normals->second.size() == x.size();
  std::size_t color = 0;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const std::vector<double>& ms = column(run, stages[k].first);
    if (k == 0 && split) {
      Series n;
      n.name = "normals";
      n.color = palette_color(color++);
      n.style = SeriesStyle::Area;
      n.x = x;
      n.base = base;
      for (std::size_t i = 0; i < x.size(); ++i) base[i] += normals->second[i];
      n.y = base;
      plot.series.push_back(std::move(n));
    }
    Series s;
    s.name = k == 0 && split ? "selection" : stages[k].second;
    s.color = palette_color(color++);
    s.style = SeriesStyle::Area;
    s.x = x;
    s.base = base;
    for (std::size_t i = 0; i < x.size(); ++i) base[i] += k == 0 && split ? ms[i] - normals->second[i] : ms[i];
    s.y = base;
    plot.series.push_back(std::move(s));
  }
  Series total;
  total.name = "total";
  total.color = "#222222";
  total.width = 1.0;
  total.x = x;
  total.y = column(run, "ms_total");
  plot.series.push_back(std::move(total));
  if (metrics.sensor_period_s > 0.0 && !x.empty()) {
    // Real time means every scan done before the next arrives.
    Series budget;
    budget.name = fmt::format("sensor period {:.0f} ms", 1000.0 * metrics.sensor_period_s);
    budget.color = "#d62728";
    budget.style = SeriesStyle::Dashed;
    budget.x = {x.front(), x.back()};
    budget.y = {1000.0 * metrics.sensor_period_s, 1000.0 * metrics.sensor_period_s};
    plot.series.push_back(std::move(budget));
  }
  return render_svg(plot);
}

std::string features_plot(const RunFolder& run, std::size_t index) {
  const std::vector<std::tuple<std::string, std::string, SeriesStyle>> lines = {
      {"planar_features", "planar features", SeriesStyle::Line},
      {"point_features", "point features", SeriesStyle::Line},
      {"planar_matches", "planar matches", SeriesStyle::Dashed},
      {"point_matches", "point matches", SeriesStyle::Dashed}};
  PlotSpec plot;
  plot.id = fmt::format("features-{}", index);
  plot.title = fmt::format("{}: features and matches per scan", run.name);
  plot.x_label = "scan";
  plot.y_label = "count";
  plot.width = 680;
  plot.legend_outside = true;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    Series s;
    s.name = std::get<1>(lines[k]);
    s.color = palette_color(k % 2 == 0 ? 0 : 1);
    s.style = std::get<2>(lines[k]);
    s.x = column(run, "scan");
    s.y = column(run, std::get<0>(lines[k]));
    plot.series.push_back(std::move(s));
  }
  return render_svg(plot);
}

std::string map_plot(const RunFolder& run, std::size_t index) {
  if (run.map.empty()) return "";
  PlotSpec plot;
  plot.id = fmt::format("map-{}", index);
  plot.title = run.map.size() < run.map_points_total
                   ? fmt::format("{}: map, top view ({} of {} points)", run.name, run.map.size(), run.map_points_total)
                   : fmt::format("{}: map, top view ({} points)", run.name, run.map.size());
  plot.x_label = "x [m]";
  plot.y_label = "y [m]";
  plot.equal_aspect = true;
  plot.width = 900;
  plot.height = 320;
  plot.legend_outside = true;
  plot.max_height = 760;
  Series planar, point;
  planar.name = "planar";
  planar.color = "#4c78a8";
  point.name = "point";
  point.color = "#e45756";
  for (Series* s : {&planar, &point}) {
    s->style = SeriesStyle::Dots;
    s->width = 1.6;
  }
  for (const form::MapPoint& m : run.map) {
    Series& s = m.type == FeatureType::Point ? point : planar;
    s.x.push_back(m.position.x());
    s.y.push_back(m.position.y());
  }
  Series path;
  path.name = "smoothed trajectory";
  path.color = "#222222";
  for (const io::StampedPose& p : run.smoothed) {
    path.x.push_back(p.pose.translation().x());
    path.y.push_back(p.pose.translation().y());
  }
  plot.series = {std::move(planar), std::move(point), std::move(path)};
  return render_svg(plot);
}

}  // namespace form::eval
