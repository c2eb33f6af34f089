// SVG plots of the HTML report: nice ticks, the data-to-pixel mapping, one polyline vertex
// per point, NaN gaps, equal aspect, escaping and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "form/error.hpp"
#include "form_eval/svg_plot.hpp"

namespace {

using namespace form::eval;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

// The `points` attribute of every polyline.
std::vector<std::string> polylines(const std::string& svg) {
  std::vector<std::string> out;
  const std::regex re("<polyline[^>]* points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

std::vector<std::string> tick_labels(const std::string& svg, const std::string& axis) {
  const std::size_t begin = svg.find("<g class=\"axis " + axis + "\"");
  const std::string part = svg.substr(begin, svg.find("</g>", begin) - begin);
  std::vector<std::string> out;
  const std::regex re("<text class=\"tick\"[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(part.begin(), part.end(), re); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

TEST(NiceTicks, StepsAreOneTwoFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(nice_step(100.0, 5), 20.0);
  EXPECT_DOUBLE_EQ(nice_step(1.0, 4), 0.2);   // 0.25 -> 0.2
  EXPECT_DOUBLE_EQ(nice_step(37.0, 5), 10.0);  // 7.4 is nearer 10 than 5 in ratio
  EXPECT_DOUBLE_EQ(nice_step(32.5, 5), 5.0);   // 6.5 -> 5
  EXPECT_DOUBLE_EQ(nice_step(0.003, 3), 0.001);
  EXPECT_DOUBLE_EQ(nice_step(900.0, 2), 500.0);
}

TEST(NiceTicks, RangeWidensOutwardToWholeSteps) {
  const AxisRange r = nice_range({-3.2, 87.5}, 5);  // step 20
  EXPECT_DOUBLE_EQ(r.lo, -20.0);
  EXPECT_DOUBLE_EQ(r.hi, 100.0);
  const std::vector<double> t = nice_ticks(r, 5);
  ASSERT_EQ(t.size(), 7u);
  EXPECT_DOUBLE_EQ(t.front(), -20.0);
  EXPECT_DOUBLE_EQ(t.back(), 100.0);
  // An exact multiple is not widened by a further step.
  const AxisRange exact = nice_range({0.0, 40.0000000001}, 4);
  EXPECT_DOUBLE_EQ(exact.hi, 40.0);
}

TEST(NiceTicks, LabelsAndLogTicks) {
  EXPECT_EQ(format_tick(0.30000000000000004, 0.1), "0.3");
  EXPECT_EQ(format_tick(-1e-17, 0.2), "0.0");
  EXPECT_EQ(format_tick(40.0, 20.0), "40");
  EXPECT_EQ(format_tick(-1.5, 0.5), "-1.5");
  EXPECT_EQ(format_tick(0.002, 0.001), "0.002");
  const std::vector<double> logs = log_ticks({0.9, 110.0}, 12);
  const std::vector<double> expected = {1, 2, 5, 10, 20, 50, 100};
  ASSERT_EQ(logs.size(), expected.size());
  for (std::size_t i = 0; i < logs.size(); ++i) EXPECT_NEAR(logs[i], expected[i], 1e-9);
  EXPECT_EQ(log_ticks({0.9, 110.0}, 4).size(), 3u);  // only 1, 10, 100
  const AxisRange none = data_range({NAN, NAN});
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
  const AxisRange single = data_range({3.0});
  EXPECT_EQ(single.lo, 2.5);
  EXPECT_EQ(single.hi, 3.5);
}

TEST(SvgPlot, PolylineHasOneVertexPerPointMappedIntoThePlotArea) {
  PlotSpec plot;
  plot.id = "p1";
  plot.width = 464;   // plot area 464 - 64 - 16 = 384 px wide
  plot.height = 276;  // 276 - 30 - 46 = 200 px high
  plot.x_range = AxisRange{0.0, 10.0};
  plot.y_range = AxisRange{0.0, 5.0};
  Series s;
  s.name = "line";
  for (int i = 0; i <= 10; ++i) {
    s.x.push_back(i);
    s.y.push_back(0.5 * i);
  }
  plot.series = {s};
  const std::string svg = render_svg(plot);
  const std::vector<std::string> lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(count(lines[0], ","), 11u);
  // (0, 0) is the bottom-left corner of the area, (10, 5) the top-right.
  EXPECT_EQ(lines[0].substr(0, lines[0].find(' ')), "64.0,230.0");
  EXPECT_EQ(lines[0].substr(lines[0].rfind(' ') + 1), "448.0,30.0");
  EXPECT_NE(svg.find("<svg id=\"p1\" class=\"plot\""), std::string::npos);
  EXPECT_NE(svg.find("data-x-lo=\"0\" data-x-hi=\"10\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"legend-entry\" data-series=\"0\""), std::string::npos);
  // Ticks every 2 on x (384 px / 90 -> 4 target ticks, step 2.5 -> 2) and 1 on y.
  const std::vector<std::string> xt = tick_labels(svg, "x-axis");
  EXPECT_EQ(xt, (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));
  const std::vector<std::string> yt = tick_labels(svg, "y-axis");
  EXPECT_EQ(yt, (std::vector<std::string>{"0", "1", "2", "3", "4", "5"}));
}

TEST(SvgPlot, NanBreaksTheLineAndAutoRangeIsNice) {
  PlotSpec plot;
  plot.id = "gaps";
  Series s;
  s.x = {0, 1, 2, 3, 4, 5};
  s.y = {0.3, 1.7, NAN, 2.2, 3.9, 4.1};
  plot.series = {s};
  const std::string svg = render_svg(plot);
  const std::vector<std::string> lines = polylines(svg);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(count(lines[0], ","), 2u);
  EXPECT_EQ(count(lines[1], ","), 3u);
  // Fitted range widened to whole ticks: every tick label is a multiple of its step.
  for (const std::string& t : tick_labels(svg, "y-axis")) {
    EXPECT_NEAR(std::fmod(std::stod(t) * 2.0, 1.0), 0.0, 1e-9) << t;
  }
  EXPECT_EQ(svg.find("NaN"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(SvgPlot, EqualAspectGivesBothAxesTheSameScale) {
  PlotSpec plot;
  plot.id = "eq";
  plot.equal_aspect = true;
  Series s;
  s.x = {0, 100};
  s.y = {0, 10};
  plot.series = {s};
  const std::string svg = render_svg(plot);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("data-x-lo=\"([^\"]+)\" data-x-hi=\"([^\"]+)\" data-y-lo=\"([^\"]+)\" "
                                                   "data-y-hi=\"([^\"]+)\" data-left=\"[^\"]+\" data-top=\"[^\"]+\" "
                                                   "data-w=\"([^\"]+)\" data-h=\"([^\"]+)\"")));
  const double sx = (std::stod(m[2]) - std::stod(m[1])) / std::stod(m[5]);
  const double sy = (std::stod(m[4]) - std::stod(m[3])) / std::stod(m[6]);
  EXPECT_NEAR(sx, sy, 1e-9);
  EXPECT_LE(std::stod(m[1]), 0.0);
  EXPECT_GE(std::stod(m[2]), 100.0);
}

TEST(SvgPlot, DotsAreOnePathAndAreasArePolygons) {
  PlotSpec plot;
  plot.id = "cloud";
  Series dots;
  dots.style = SeriesStyle::Dots;
  for (int i = 0; i < 500; ++i) {
    dots.x.push_back(i % 25);
    dots.y.push_back(i / 25);
  }
  Series area;
  area.style = SeriesStyle::Area;
  area.x = {0, 1, 2};
  area.y = {2, 3, 2};
  area.base = {1, 1, 1};
  plot.series = {dots, area};
  const std::string svg = render_svg(plot);
  EXPECT_EQ(count(svg, "h0"), 500u);
  EXPECT_EQ(count(svg, "<path "), 1u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("<polygon[^>]* points=\"([^\"]*)\"")));
  EXPECT_EQ(count(m[1], ","), 6u);  // 3 along the top, 3 back along the base
}

TEST(SvgPlot, TextIsEscapedAndBadInputThrows) {
  PlotSpec plot;
  plot.id = "esc";
  plot.title = "a < b & \"c\"";
  Series s;
  s.name = "<script>";
  s.x = {0, 1};
  s.y = {0, 1};
  plot.series = {s};
  const std::string svg = render_svg(plot);
  EXPECT_NE(svg.find("a &lt; b &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<script>"), std::string::npos);
  EXPECT_EQ(xml_escape("it's"), "it&#39;s");

  plot.series[0].y = {0};
  EXPECT_THROW(render_svg(plot), form::Error);
  plot.series[0].y = {0, 1};
  plot.id = "bad id\"";
  EXPECT_THROW(render_svg(plot), form::Error);
}

TEST(SvgPlot, NonNegativeDataStartsAtZero) {
  PlotSpec plot;
  plot.id = "counts";
  Series s;
  s.x = {0, 1, 2};
  s.y = {0, 7000, 6500};
  plot.series = {s};
  const std::vector<std::string> yt = tick_labels(render_svg(plot), "y-axis");
  ASSERT_FALSE(yt.empty());
  EXPECT_EQ(yt.front(), "0");  // not -2000 from padding below the data
}

TEST(SvgPlot, LegendOutsideNarrowsTheAreaAndMaxHeightFitsTheData) {
  PlotSpec plot;
  plot.id = "wide";
  plot.width = 600;
  plot.legend_outside = true;
  Series s;
  s.name = "abcdefghij";  // legend 34 + 62 = 96 px wide
  s.x = {0, 1};
  s.y = {0, 1};
  plot.series = {s};
  const std::string svg = render_svg(plot);
  EXPECT_NE(svg.find("data-w=\"414\""), std::string::npos);  // 600 - 64 - 16 - (96 + 10)
  EXPECT_NE(svg.find("<g class=\"legend\" font-size=\"11\"><rect x=\"488.0\""), std::string::npos);

  PlotSpec map;
  map.id = "tall";
  map.width = 480;   // area 400 px wide
  map.height = 176;  // area 100 px high at least
  map.max_height = 876;
  map.equal_aspect = true;
  Series square;
  square.x = {0, 10};
  square.y = {0, 10};
  map.series = {square};
  EXPECT_NE(render_svg(map).find("height=\"476\""), std::string::npos);  // area 400 x 400
  map.max_height = 300;
  EXPECT_NE(render_svg(map).find("height=\"300\""), std::string::npos);
}

TEST(SvgPlot, LogAxisTicksAtOneTwoFive) {
  PlotSpec plot;
  plot.id = "log";
  plot.log_x = true;
  plot.width = 720;
  Series s;
  s.x = {1, 2, 5, 10, 20, 30, 50, 100};
  s.y = {0.1, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0};
  s.markers = true;
  plot.series = {s};
  const std::string svg = render_svg(plot);
  EXPECT_EQ(tick_labels(svg, "x-axis"), (std::vector<std::string>{"1", "2", "5", "10", "20", "50", "100"}));
  EXPECT_EQ(count(svg, "<circle"), 8u);
  EXPECT_EQ(palette_color(0), palette_color(10));
  EXPECT_NE(palette_color(0), palette_color(1));
}

}  // namespace
