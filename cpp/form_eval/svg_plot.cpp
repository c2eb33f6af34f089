#include "form_eval/svg_plot.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "form/error.hpp"

namespace form::eval {
namespace {

// Margins around the plot area [px]: room for tick labels, axis labels and the title.
constexpr double kLeft = 64, kRight = 16, kTop = 30, kBottom = 46;

struct Frame {
  double left = kLeft, top = kTop, w = 0, h = 0;
  int height = 0;  // of the whole <svg>: plot.height, or fitted to the data (max_height)
  AxisRange x, y;
  bool log_x = false;
  double px(double v) const {
    const double t = log_x ? (std::log10(v) - std::log10(x.lo)) / (std::log10(x.hi) - std::log10(x.lo))
                           : (v - x.lo) / (x.hi - x.lo);
    return left + t * w;
  }
  double py(double v) const { return top + h - (v - y.lo) / (y.hi - y.lo) * h; }
};

bool finite_point(const Series& s, std::size_t i, bool log_x) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!log_x || s.x[i] > 0);
}

void check(const PlotSpec& plot) {
  for (char c : plot.id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') {
      throw Error("svg plot: id '" + plot.id + "' may only hold letters, digits, '-' and '_'");
    }
  }
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size() || (!s.base.empty() && s.base.size() != s.y.size())) {
      throw Error("svg plot '" + plot.id + "': series '" + s.name + "' has x, y (and base) of different lengths");
    }
  }
}

// Size of the legend box [px]; zero without named series.
std::pair<double, double> legend_size(const PlotSpec& plot) {
  std::size_t longest = 0, entries = 0;
  for (const Series& s : plot.series) {
    if (s.name.empty()) continue;
    longest = std::max(longest, s.name.size());
    ++entries;
  }
  if (!plot.legend || entries == 0) return {0.0, 0.0};
  return {34 + 6.2 * static_cast<double>(longest), 8 + 16 * static_cast<double>(entries)};
}

// Range of non-negative data (counts, times) starts at 0 instead of a padded negative.
AxisRange padded(const std::vector<double>& values, double pad) {
  AxisRange r = data_range(values, pad);
  const AxisRange raw = data_range(values);
  if (raw.lo >= 0.0 && r.lo < 0.0 && !values.empty()) r.lo = 0.0;
  return r;
}

// Data ranges of both axes: fixed, fitted to nice numbers, or stretched to equal scales.
Frame fit_frame(const PlotSpec& plot) {
  Frame f;
  const double legend_w = plot.legend_outside ? legend_size(plot).first : 0.0;
  f.w = plot.width - kLeft - kRight - (legend_w > 0 ? legend_w + 10 : 0.0);
  f.h = plot.height - kTop - kBottom;
  f.height = plot.height;
  f.log_x = plot.log_x;
  std::vector<double> xs, ys;
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!finite_point(s, i, plot.log_x)) continue;
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
      if (s.style == SeriesStyle::Area) ys.push_back(s.base.empty() ? 0.0 : s.base[i]);
    }
  }
  if (plot.log_x) {
    const AxisRange r = data_range(xs);
    f.x = xs.empty() ? AxisRange{1, 10} : AxisRange{std::max(r.lo, 1e-12) / 1.15, std::max(r.hi, 1e-12) * 1.15};
  } else {
    f.x = plot.equal_aspect ? data_range(xs, 0.04) : nice_range(data_range(xs), static_cast<int>(f.w / 90));
  }
  f.y = plot.equal_aspect ? data_range(ys, 0.04) : nice_range(padded(ys, 0.02), static_cast<int>(f.h / 50));
  if (plot.equal_aspect && plot.max_height > 0) {
    // As tall as the data needs at the full width, within [plot.height, max_height].
    const double wanted = f.w * (f.y.hi - f.y.lo) / (f.x.hi - f.x.lo);
    f.h = std::clamp(wanted, plot.height - kTop - kBottom, std::max(plot.max_height, plot.height) - kTop - kBottom);
    f.height = static_cast<int>(std::lround(f.h + kTop + kBottom));
  }
  if (plot.equal_aspect && !plot.log_x) {
    // The larger of the two scales wins; the other axis is widened about its centre.
    const double scale = std::max((f.x.hi - f.x.lo) / f.w, (f.y.hi - f.y.lo) / f.h);
    const double cx = 0.5 * (f.x.lo + f.x.hi), cy = 0.5 * (f.y.lo + f.y.hi);
    f.x = {cx - 0.5 * scale * f.w, cx + 0.5 * scale * f.w};
    f.y = {cy - 0.5 * scale * f.h, cy + 0.5 * scale * f.h};
  }
  if (plot.x_range) f.x = *plot.x_range;
  if (plot.y_range) f.y = *plot.y_range;
  return f;
}

void axes(const PlotSpec& plot, const Frame& f, std::string& out) {
  const std::vector<double> xt = f.log_x ? log_ticks(f.x, static_cast<int>(f.w / 40))
                                         : nice_ticks(f.x, static_cast<int>(f.w / 90));
  const std::vector<double> yt = nice_ticks(f.y, static_cast<int>(f.h / 50));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  const double bottom = f.top + f.h;
  out += "<g class=\"grid\" stroke=\"#e3e3e3\" stroke-width=\"1\">";
  for (double t : xt) out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\"/>", f.px(t), f.top, bottom);
  for (double t : yt) out += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\"/>", f.py(t), f.left, f.left + f.w);
  out += "</g>";
  out += "<g class=\"axis x-axis\" font-size=\"11\" text-anchor=\"middle\" fill=\"#333\">";
  for (double t : xt) {
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#555\"/>", f.px(t),
                       bottom, bottom + 4);
    out += fmt::format("<text class=\"tick\" x=\"{:.1f}\" y=\"{:.1f}\">{}</text>", f.px(t), bottom + 16,
                       format_tick(t, f.log_x ? t : xstep));
  }
  out += fmt::format("<text class=\"label\" x=\"{:.1f}\" y=\"{:.1f}\">{}</text></g>", f.left + f.w / 2,
                     bottom + 36, xml_escape(plot.x_label));
  out += "<g class=\"axis y-axis\" font-size=\"11\" text-anchor=\"end\" fill=\"#333\">";
  for (double t : yt) {
    out += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#555\"/>", f.py(t),
                       f.left - 4, f.left);
    out += fmt::format("<text class=\"tick\" x=\"{:.1f}\" y=\"{:.1f}\">{}</text>", f.left - 7, f.py(t) + 4,
                       format_tick(t, ystep));
  }
  const double ly = f.top + f.h / 2;
  out += fmt::format(
      "<text class=\"label\" text-anchor=\"middle\" x=\"14\" y=\"{0:.1f}\" transform=\"rotate(-90 14 {0:.1f})\">{1}"
      "</text></g>",
      ly, xml_escape(plot.y_label));
  out += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#888\"/>",
                     f.left, f.top, f.w, f.h);
}

std::string point(const Frame& f, double x, double y) { return fmt::format("{:.1f},{:.1f}", f.px(x), f.py(y)); }

void series_body(const Series& s, const Frame& f, std::string& out) {
  const std::size_t n = s.x.size();
  if (s.style == SeriesStyle::Line || s.style == SeriesStyle::Dashed) {
    const std::string dash = s.style == SeriesStyle::Dashed ? " stroke-dasharray=\"6 4\"" : "";
    std::string pts;
    auto flush = [&] {
      if (!pts.empty()) {
        out += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"{} points=\"{}\"/>",
                           s.color, s.width, dash, pts);
      }
      pts.clear();
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite_point(s, i, f.log_x)) {
        flush();
        continue;
      }
      if (!pts.empty()) pts += ' ';
      pts += point(f, s.x[i], s.y[i]);
    }
    flush();
  }
  if (s.style == SeriesStyle::Markers || s.markers) {
    out += fmt::format("<g fill=\"{}\">", s.color);
    for (std::size_t i = 0; i < n; ++i) {
      if (finite_point(s, i, f.log_x)) {
        out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\"/>", f.px(s.x[i]), f.py(s.y[i]), 1.5 * s.width);
      }
    }
    out += "</g>";
  }
  if (s.style == SeriesStyle::Dots) {
    // Zero-length segments with round caps: one element for thousands of points.
    std::string d;
    d.reserve(n * 14);
    for (std::size_t i = 0; i < n; ++i) {
      if (finite_point(s, i, f.log_x)) d += fmt::format("M{:.1f} {:.1f}h0", f.px(s.x[i]), f.py(s.y[i]));
    }
    out += fmt::format("<path fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" d=\"{}\"/>",
                       s.color, s.width, d);
  } else if (s.style == SeriesStyle::Area) {  // up along y, back along the base
    std::string pts;
    auto finite_or = [](double v, double fallback) { return std::isfinite(v) ? v : fallback; };
    for (std::size_t i = 0; i < n; ++i) {
      const double b = s.base.empty() ? 0.0 : finite_or(s.base[i], 0.0);
      pts += point(f, s.x[i], finite_or(s.y[i], b)) + ' ';
    }
    for (std::size_t i = n; i-- > 0;) pts += point(f, s.x[i], s.base.empty() ? 0.0 : finite_or(s.base[i], 0.0)) + ' ';
    if (!pts.empty()) pts.pop_back();
    out += fmt::format("<polygon fill=\"{}\" fill-opacity=\"0.85\" stroke=\"none\" points=\"{}\"/>", s.color, pts);
  }
}

void legend(const PlotSpec& plot, const Frame& f, std::string& out) {
  const auto [w, h] = legend_size(plot);
  if (w == 0.0) return;
  // Inside the top-right corner, or right of the plot area when it would hide dense data.
  const double x = plot.legend_outside ? f.left + f.w + 10 : f.left + f.w - w - 6;
  const double y = plot.legend_outside ? f.top : f.top + 6;
  out += fmt::format("<g class=\"legend\" font-size=\"11\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" "
                     "height=\"{:.1f}\" fill=\"#fff\" fill-opacity=\"0.85\" stroke=\"#ccc\"/>",
                     x, y, w, h);
  double row = y + 14;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    if (s.name.empty()) continue;
    const bool thick = s.style == SeriesStyle::Area || s.style == SeriesStyle::Dots || s.style == SeriesStyle::Markers;
    out += fmt::format(
        "<g class=\"legend-entry\" data-series=\"{}\"><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
        "stroke=\"{}\" stroke-width=\"{}\"{}/><text x=\"{:.1f}\" y=\"{:.1f}\" fill=\"#222\">{}</text></g>",
        k, x + 6, row - 4, x + 24, row - 4, s.color, thick ? 6.0 : s.width,
        s.style == SeriesStyle::Dashed ? " stroke-dasharray=\"6 4\"" : "", x + 29, row, xml_escape(s.name));
    row += 16;
  }
  out += "</g>";
}

}  // namespace

std::string render_svg(const PlotSpec& plot) {
  check(plot);
  const Frame f = fit_frame(plot);
  std::string out = fmt::format(
      "<svg id=\"{0}\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{1}\" height=\"{2}\" "
      "viewBox=\"0 0 {1} {2}\" font-family=\"sans-serif\" data-x-lo=\"{3}\" data-x-hi=\"{4}\" data-y-lo=\"{5}\" "
      "data-y-hi=\"{6}\" data-left=\"{7}\" data-top=\"{8}\" data-w=\"{9}\" data-h=\"{10}\" data-log-x=\"{11}\">",
      plot.id, plot.width, f.height, f.x.lo, f.x.hi, f.y.lo, f.y.hi, f.left, f.top, f.w, f.h, plot.log_x ? 1 : 0);
  out += fmt::format("<title>{}</title>", xml_escape(plot.title));
  out += fmt::format("<rect width=\"{}\" height=\"{}\" fill=\"#fff\"/>", plot.width, f.height);
  out += fmt::format("<text class=\"title\" x=\"{:.1f}\" y=\"19\" text-anchor=\"middle\" font-size=\"13\" "
                     "font-weight=\"bold\" fill=\"#222\">{}</text>",
                     plot.width / 2.0, xml_escape(plot.title));
  axes(plot, f, out);
  out += fmt::format("<clipPath id=\"{}-clip\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\"/></clipPath>",
                     plot.id, f.left, f.top, f.w, f.h);
  out += fmt::format("<g clip-path=\"url(#{}-clip)\">", plot.id);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    out += fmt::format("<g class=\"series\" data-series=\"{}\" data-name=\"{}\">", k, xml_escape(plot.series[k].name));
    series_body(plot.series[k], f, out);
    out += "</g>";
  }
  out += "</g>";
  legend(plot, f, out);
  out += fmt::format("<text class=\"readout\" x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\" fill=\"#555\"></text>",
                     f.left + 6, f.top + 14);
  out += "</svg>";
  return out;
}

std::string palette_color(std::size_t index) {
  static constexpr const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                            "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kColors[index % 10];
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace form::eval
