#include "form_eval/report_html.hpp"

#include <fmt/core.h>

#include "form/error.hpp"
#include "form_eval/report_html_sections.hpp"
#include "form_eval/svg_plot.hpp"

namespace form::eval {
namespace {

const char* kStyle = R"(
body{font-family:sans-serif;margin:0 auto;max-width:1500px;padding:12px 24px;color:#222;background:#fafafa}
h1{font-size:22px;margin:8px 0}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ccc}
h3{font-size:15px;margin:16px 0 6px}
nav a{margin-right:14px;color:#1f5fa0}
.note{color:#555;font-size:13px}
.plots{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}
svg.plot{background:#fff;border:1px solid #ddd;max-width:100%;height:auto}
table.summary{border-collapse:collapse;font-size:13px;background:#fff}
table.summary th,table.summary td{border:1px solid #ccc;padding:3px 8px;text-align:right}
table.summary th{background:#eee;text-align:center}table.summary td:first-child{text-align:left}
pre{background:#fff;border:1px solid #ddd;padding:8px;font-size:12px;max-height:320px;overflow:auto}
)";

// Mouse readout in data coordinates, and legend entries that hide or show their series.
// Sets data-interactive on every plot it wired and data-script-ran on <body>.
const char* kScript = R"(
(function () {
  function fmt(v) { var a = Math.abs(v); return a >= 100 ? v.toFixed(0) : a >= 1 ? v.toFixed(2) : v.toPrecision(3); }
  var plots = document.querySelectorAll('svg.plot');
  plots.forEach(function (svg) {
    var d = svg.dataset, ro = svg.querySelector('.readout');
    var n = function (k) { return parseFloat(d[k]); };
    svg.addEventListener('mousemove', function (ev) {
      var r = svg.getBoundingClientRect(), s = svg.viewBox.baseVal.width / r.width;
      var tx = ((ev.clientX - r.left) * s - n('left')) / n('w');
      var ty = 1 - ((ev.clientY - r.top) * s - n('top')) / n('h');
      if (tx < 0 || tx > 1 || ty < 0 || ty > 1) { ro.textContent = ''; return; }
      var x = d.logX === '1'
        ? Math.pow(10, Math.log10(n('xLo')) + tx * (Math.log10(n('xHi')) - Math.log10(n('xLo'))))
        : n('xLo') + tx * (n('xHi') - n('xLo'));
      var y = n('yLo') + ty * (n('yHi') - n('yLo'));
      ro.textContent = 'x ' + fmt(x) + '   y ' + fmt(y);
    });
    svg.addEventListener('mouseleave', function () { ro.textContent = ''; });
    svg.querySelectorAll('.legend-entry').forEach(function (e) {
      e.style.cursor = 'pointer';
      e.addEventListener('click', function () {
        var g = svg.querySelector('.series[data-series="' + e.dataset.series + '"]');
        var hidden = g.style.display === 'none';
        g.style.display = hidden ? '' : 'none';
        e.style.opacity = hidden ? 1 : 0.4;
      });
    });
    svg.setAttribute('data-interactive', '1');
  });
  document.body.setAttribute('data-script-ran', String(plots.length));
})();
)";

std::string section(const std::string& id, const std::string& title, const std::string& note, const std::string& body) {
  std::string out = fmt::format("<section id=\"{}\"><h2>{}</h2>", id, xml_escape(title));
  if (!note.empty()) out += fmt::format("<p class=\"note\">{}</p>", note);
  return out + body + "</section>\n";
}

std::string plots(const std::string& svgs) { return "<div class=\"plots\">" + svgs + "</div>"; }

}  // namespace

GroupBy parse_group_by(const std::string& text) {
  if (text == "parent") return GroupBy::Parent;
  if (text == "name") return GroupBy::Name;
  if (text == "none") return GroupBy::None;
  throw Error("--group-by must be parent, name or none, got '" + text + "'");
}

std::string render_report_html(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics,
                               const ReportOptions& options) {
  if (runs.empty()) throw Error("report: no run folder given");
  if (runs.size() != metrics.size()) throw Error("report: one RunMetrics per run folder is needed");
  bool any_gt = false, any_map = false;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    any_gt = any_gt || metrics[i].smoothed.has_value();
    any_map = any_map || !runs[i].map.empty();
  }
  std::string body;
  body += section("summary", "Summary",
                  "Hz: scans per second of compute (sum of ms_total). RTE_j: RMS over windows of j metres of "
                  "ground-truth path of the relative-pose error; smoothed = each pose when it left the window, "
                  "causal = each pose when its scan arrived.",
                  summary_table(runs, metrics));

  std::string traj;
  for (std::size_t i = 0; i < runs.size(); ++i) traj += trajectory_plots(runs[i], metrics[i], i);
  body += section("trajectory", "Trajectory",
                  any_gt ? "Estimates moved so that their first matched pose equals the ground truth's."
                         : "No ground truth given: estimates only.",
                  plots(traj));

  if (any_gt) {
    body += section("rte", "RTE over window size",
                    "Small windows measure local smoothness, long ones drift (the paper's window figure).",
                    plots(rte_window_plot(runs, metrics)));
  }
  const std::string success = success_plots(runs, metrics, options.group_by);
  if (!success.empty()) {
    body += section("success", "Success rate",
                    "Share of runs whose RTE_1 / RTE_30 is below each threshold (the paper's success curves).",
                    plots(success));
  }

  std::string timing, features, maps;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    timing += timing_plot(runs[i], metrics[i], i);
    features += features_plot(runs[i], i);
    maps += map_plot(runs[i], i);
  }
  body += section("timing", "Time per scan", "Stages stacked in pipeline order; the black line is the total.",
                  plots(timing));
  body += section("features", "Features per scan", "", plots(features));
  if (any_map) body += section("map", "Map", "Final map points, subsampled for display.", plots(maps));

  std::string config;
  for (const RunFolder& r : runs) {
    if (r.config_yaml.empty()) continue;
    config += fmt::format("<details><summary>{}</summary><pre>{}</pre></details>", xml_escape(r.name),
                          xml_escape(r.config_yaml));
  }
  if (!config.empty()) body += section("config", "Configuration", "", config);

  std::string nav = "<nav><a href=\"#summary\">summary</a><a href=\"#trajectory\">trajectory</a>";
  if (any_gt) nav += "<a href=\"#rte\">RTE over window</a>";
  if (!success.empty()) nav += "<a href=\"#success\">success rate</a>";
  nav += "<a href=\"#timing\">timing</a><a href=\"#features\">features</a>";
  if (any_map) nav += "<a href=\"#map\">map</a>";
  if (!config.empty()) nav += "<a href=\"#config\">configuration</a>";
  nav += "</nav>";

  std::string runs_list;
  for (const RunFolder& r : runs) runs_list += (runs_list.empty() ? "" : ", ") + xml_escape(r.dir);
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{0}</title>"
      "<style>{1}</style></head>\n<body><h1>{0}</h1><p class=\"note\">Run folders: {2}</p>{3}\n{4}"
      "<script>{5}</script></body></html>\n",
      xml_escape(options.title), kStyle, runs_list, nav, body, kScript);
}

}  // namespace form::eval
