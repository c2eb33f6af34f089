#pragma once
// Small x-y plots written as inline SVG: axes with nice ticks, grid, title, axis labels,
// a legend, and series drawn as lines, markers, dots or filled bands. The output has no
// external references, so it can be pasted into a self-contained HTML page.
//
// Each <svg class="plot"> carries its data-to-pixel mapping as data-* attributes
// (data-x-lo/hi, data-y-lo/hi, data-left/top/w/h, data-log-x), so a page script can turn
// mouse positions back into data coordinates.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "form_eval/svg_plot_ticks.hpp"

namespace form::eval {

enum class SeriesStyle {
  Line,     // polyline; a NaN in x or y breaks it into pieces
  Dashed,   // as Line, dashed
  Markers,  // a circle at each point
  Dots,     // many tiny dots in one path (point clouds)
  Area,     // band filled between `base` (or 0) and y
};

struct Series {
  std::string name;  // legend text; empty = not in the legend
  std::string color = "#1f77b4";
  std::vector<double> x, y;
  SeriesStyle style = SeriesStyle::Line;
  std::vector<double> base;  // Area only: lower edge, same length as y (empty = 0)
  double width = 1.5;        // stroke width, or dot diameter [px]
  bool markers = false;      // Line/Dashed: also a circle at each point
};

struct PlotSpec {
  std::string id;  // id of the <svg> element (letters, digits, '-', '_')
  std::string title, x_label, y_label;
  int width = 560, height = 360;
  bool equal_aspect = false;  // one data unit is as long on both axes (maps, trajectories)
  bool log_x = false;         // logarithmic x axis (all x must be > 0)
  std::optional<AxisRange> x_range, y_range;  // fixed ranges instead of fitting the data
  int max_height = 0;         // equal_aspect: grow the height up to this to fill the width (0 = fixed)
  bool legend = true;
  bool legend_outside = false;  // legend right of the plot area (the area gets narrower)
  std::vector<Series> series;
};

// The <svg> element. Throws form::Error when a series' x and y (or base) lengths differ
// or the id has characters other than letters, digits, '-' and '_'.
std::string render_svg(const PlotSpec& plot);

// Colour `index` of a qualitative palette (repeats after 10).
std::string palette_color(std::size_t index);

// &, <, >, " and ' as entities, for text and attribute values.
std::string xml_escape(std::string_view text);

}  // namespace form::eval
