// The report's inputs and page: run folders (poses, stats.csv, map.ply, ground truth),
// their metrics, the success curves, and the self-contained HTML page.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <unistd.h>

#include "form/error.hpp"
#include "form_eval/report_html.hpp"
#include "form_eval/report_html_map.hpp"
#include "form_io/map_writer.hpp"

namespace {

namespace fs = std::filesystem;
using namespace form::eval;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A straight drive along x at 1 m per scan, 10 Hz; the estimate stretched by `scale`.
form::io::Trajectory line(int n, double scale) {
  form::io::Trajectory t;
  for (int k = 0; k < n; ++k) {
    form::Pose p = form::Pose::Identity();
    p.translation() = Eigen::Vector3d(scale * k, 0.0, 0.01 * k);
    t.push_back({0.1 * k, p});
  }
  return t;
}

std::string stats_csv(int n) {
  std::string s =
      "scan,stamp,planar_features,point_features,planar_matches,point_matches,icp_iterations,window_size,keyscans,"
      "map_points,ms_extract,ms_map,ms_match,ms_semilinear,ms_full,ms_marginalize,ms_total\n";
  for (int k = 0; k < n; ++k) {
    s += std::to_string(k) + "," + std::to_string(0.1 * k) + ",400,100,300,80,3,5,3,1000,1,2,3,1,2,1,10\n";
  }
  return s;
}

class RunFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("form_report_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    make_run(root_ / "form" / "seq1", 1.0, true);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path make_run(const fs::path& dir, double scale, bool with_map) {
    fs::create_directories(dir);
    form::io::write_trajectory((dir / "poses_causal.tum").string(), line(50, scale), form::io::TrajectoryFormat::Tum);
    form::io::write_trajectory((dir / "poses_smoothed.tum").string(), line(50, scale), form::io::TrajectoryFormat::Tum);
    write_text(dir / "stats.csv", stats_csv(50));
    write_text(dir / "config.yaml", "voxel_size: 0.5\n");
    if (with_map) {
      std::vector<form::MapPoint> map;
      for (int i = 0; i < 1000; ++i) {
        map.push_back({Eigen::Vector3d(0.05 * i, i % 7, 1.0), i / 10, i % 4 == 0 ? form::FeatureType::Point
                                                                                  : form::FeatureType::Planar});
      }
      form::io::write_map_ply((dir / "map.ply").string(), map);
    }
    return dir;
  }

  fs::path root_;
};

TEST_F(RunFolderTest, LoadsEverythingAndFindsGroundTruthInTheFolder) {
  const fs::path dir = root_ / "form" / "seq1";
  form::io::write_trajectory((dir / "ground_truth.tum").string(), line(50, 1.0), form::io::TrajectoryFormat::Tum);
  const RunFolder run = load_run_folder(dir.string(), "", 300);
  EXPECT_EQ(run.name, "seq1");
  EXPECT_EQ(run.causal.size(), 50u);
  EXPECT_EQ(num_rows(run.stats), 50u);
  EXPECT_EQ(run.stats.at("ms_total").back(), 10.0);
  EXPECT_EQ(run.config_yaml, "voxel_size: 0.5\n");
  EXPECT_EQ(run.map_points_total, 1000u);
  EXPECT_EQ(run.map.size(), 250u);  // every 4th point: ceil(1000 / 300) = 4
  EXPECT_EQ(run.map[1].scan, 0);
  EXPECT_EQ(run.map[1].type, form::FeatureType::Point);  // point 4
  EXPECT_FLOAT_EQ(static_cast<float>(run.map[1].position.x()), 0.2f);
  ASSERT_TRUE(run.ground_truth.has_value());

  const RunMetrics m = compute_metrics(run);
  EXPECT_EQ(m.scans, 50u);
  EXPECT_NEAR(m.duration_s, 4.9, 1e-9);
  EXPECT_NEAR(m.hz, 100.0, 1e-9);  // 10 ms a scan
  EXPECT_NEAR(m.sensor_period_s, 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(m.planar_per_scan, 400.0);
  ASSERT_TRUE(m.smoothed.has_value());
  EXPECT_NEAR(m.smoothed->rte1.trans_rmse_m, 0.0, 1e-9);  // perfect estimate
  EXPECT_EQ(m.smoothed->rte.size(), kReportWindows.size());
  EXPECT_TRUE(std::isnan(m.smoothed->rte.back().trans_rmse_m));  // 100 m window > 49 m path
}

TEST_F(RunFolderTest, KittiPosesTakeTheirStampsFromTheTimesFiles) {
  const fs::path dir = root_ / "form" / "kitti";
  make_run(dir, 1.0, false);
  for (const char* kind : {"causal", "smoothed"}) {
    fs::remove(dir / (std::string("poses_") + kind + ".tum"));
    form::io::Trajectory t = line(50, 1.0);
    for (auto& p : t) p.stamp += 100.0;
    form::io::write_trajectory((dir / (std::string("poses_") + kind + ".txt")).string(), t,
                               form::io::TrajectoryFormat::Kitti);
    form::io::write_kitti_times((dir / (std::string("times_") + kind + ".txt")).string(), t);
  }
  const RunFolder run = load_run_folder(dir.string(), "");
  ASSERT_EQ(run.smoothed.size(), 50u);
  EXPECT_NEAR(run.smoothed[3].stamp, 100.3, 1e-9);
  EXPECT_NEAR(run.causal.back().pose.translation().x(), 49.0, 1e-9);
}

TEST_F(RunFolderTest, EstimateIsMovedIntoTheGroundTruthFrame) {
  const fs::path dir = root_ / "form" / "seq1";
  form::io::Trajectory gt = line(50, 1.0);
  for (auto& p : gt) p.pose.translation() += Eigen::Vector3d(5, -3, 2);
  form::io::write_trajectory((dir / "gt.tum").string(), gt, form::io::TrajectoryFormat::Tum);
  const RunMetrics m = compute_metrics(load_run_folder(dir.string(), (dir / "gt.tum").string()));
  ASSERT_EQ(m.causal->est_in_gt.size(), 50u);
  EXPECT_NEAR((m.causal->est_in_gt[7].pose.translation() - gt[7].pose.translation()).norm(), 0.0, 1e-9);
}

TEST_F(RunFolderTest, MissingOrBadFilesNameTheFolderAndFile) {
  const fs::path dir = root_ / "form" / "seq1";
  auto message = [](const std::string& d) {
    try {
      load_run_folder(d, "");
    } catch (const form::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message((root_ / "nope").string()).find("nope: no such run folder"), std::string::npos);
  write_text(dir / "stats.csv", "scan,stamp\n0,0\n");
  EXPECT_NE(message(dir.string()).find("stats.csv: header has no 'planar_features' column"), std::string::npos);
  write_text(dir / "stats.csv", stats_csv(2) + "3,0.3,x,1,1,1,1,1,1,1,1,1,1,1,1,1,1\n");
  EXPECT_NE(message(dir.string()).find("stats.csv:4: bad number 'x' in column planar_features"), std::string::npos);
  write_text(dir / "stats.csv", stats_csv(2) + "3,0.3\n");
  EXPECT_NE(message(dir.string()).find("stats.csv:4: 2 values, header has 17"), std::string::npos);
  fs::remove(dir / "stats.csv");
  EXPECT_NE(message(dir.string()).find("seq1: not a run folder: no stats.csv"), std::string::npos);
  fs::remove(dir / "poses_causal.tum");
  EXPECT_NE(message(dir.string()).find("seq1: not a run folder: no poses_causal.tum/.txt/.csv"), std::string::npos);
}

TEST_F(RunFolderTest, MapPlyErrors) {
  const fs::path ply = root_ / "form" / "seq1" / "map.ply";
  const std::string full = [&] {
    std::ifstream in(ply, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  std::ofstream(ply, std::ios::binary) << full.substr(0, full.size() - 5);
  EXPECT_THROW(read_map_ply(ply.string()), form::Error);
  write_text(ply, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  EXPECT_THROW(read_map_ply(ply.string()), form::Error);
  write_text(ply, "not a ply\n");
  EXPECT_THROW(read_map_ply(ply.string()), form::Error);
  // Only x, y, z (double): scan 0 and planar.
  {
    std::ofstream out(ply, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
        << "property double z\nend_header\n";
    const double xyz[3] = {1.5, -2.0, 3.25};
    out.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  const auto points = read_map_ply(ply.string());
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].position, Eigen::Vector3d(1.5, -2.0, 3.25));
  EXPECT_EQ(points[0].type, form::FeatureType::Planar);
}

TEST(SuccessCurve, StepsUpAtEachValueAndIgnoresFailures) {
  const Curve c = success_curve({0.3, NAN, 0.1, 0.5}, 1.0);
  const std::vector<double> x = {0, 0.1, 0.1, 0.3, 0.3, 0.5, 0.5, 1.0};
  const std::vector<double> y = {0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75};
  EXPECT_EQ(c.x, x);
  EXPECT_EQ(c.y, y);
  const Curve cut = success_curve({0.3, 2.0}, 1.0);  // 2.0 is beyond the plot
  EXPECT_EQ(cut.y.back(), 0.5);
}

TEST_F(RunFolderTest, PageIsSelfContainedAndHasThePlotsOfWhatIsThere) {
  make_run(root_ / "form" / "seq2", 1.05, false);
  make_run(root_ / "kiss" / "seq1", 1.1, false);
  const std::string gt = (root_ / "gt.tum").string();
  form::io::write_trajectory(gt, line(50, 1.0), form::io::TrajectoryFormat::Tum);
  std::vector<RunFolder> runs;
  std::vector<RunMetrics> metrics;
  for (const char* d : {"form/seq1", "form/seq2", "kiss/seq1"}) {
    runs.push_back(load_run_folder((root_ / d).string(), gt));
    metrics.push_back(compute_metrics(runs.back()));
  }
  ReportOptions options;
  options.title = "T & <b>";
  const std::string html = render_report_html(runs, metrics, options);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>T &amp; &lt;b&gt;</title>"), std::string::npos);
  // 3 runs x (2 trajectory views + timing + features) + RTE + 2 success + 1 map.
  EXPECT_EQ(count(html, "<svg "), 16u);
  for (const char* id : {"traj-top-2", "traj-side-0", "rte-window", "success-rte1", "success-rte30", "timing-1",
                         "features-2", "map-0"}) {
    EXPECT_NE(html.find(std::string("<svg id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_EQ(html.find("id=\"map-1\""), std::string::npos);
  // Grouped by parent folder: two curves (smoothed, causal) per pipeline.
  EXPECT_NE(html.find("form (2 runs) smoothed"), std::string::npos);
  EXPECT_NE(html.find("kiss (1 run) causal"), std::string::npos);
  // Trajectory polylines: one vertex per pose (ground truth, causal, smoothed).
  const std::size_t top = html.find("<svg id=\"traj-top-0\"");
  const std::string svg = html.substr(top, html.find("</svg>", top) - top);
  const std::regex re("points=\"([^\"]*)\"");
  int lines = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it, ++lines) {
    EXPECT_EQ(count((*it)[1], ","), 50u);
  }
  EXPECT_EQ(lines, 3);
  // No network: no URLs besides the SVG namespace, no external resources.
  std::string stripped = html;
  for (std::size_t p; (p = stripped.find("http://www.w3.org/2000/svg")) != std::string::npos;) stripped.erase(p, 26);
  EXPECT_EQ(stripped.find("http:"), std::string::npos);
  EXPECT_EQ(stripped.find("https:"), std::string::npos);
  EXPECT_EQ(stripped.find("src="), std::string::npos);
  EXPECT_EQ(stripped.find("<link"), std::string::npos);
  EXPECT_EQ(stripped.find("@import"), std::string::npos);
  EXPECT_EQ(count(html, "<script>"), 1u);
}

TEST_F(RunFolderTest, WithoutGroundTruthOrMapTheErrorPlotsAreLeftOut) {
  const fs::path dir = root_ / "form" / "seq1";
  fs::remove(dir / "map.ply");
  const RunFolder run = load_run_folder(dir.string(), "");
  const std::string html = render_report_html({run}, {compute_metrics(run)}, ReportOptions{});
  EXPECT_EQ(count(html, "<svg "), 4u);  // top, side, timing, features
  EXPECT_EQ(html.find("rte-window"), std::string::npos);
  EXPECT_EQ(html.find("success-rte"), std::string::npos);
  EXPECT_EQ(html.find("id=\"map-0\""), std::string::npos);
  EXPECT_NE(html.find("No ground truth given"), std::string::npos);
  EXPECT_THROW(render_report_html({}, {}, ReportOptions{}), form::Error);
  EXPECT_THROW(parse_group_by("pipeline"), form::Error);
  EXPECT_EQ(parse_group_by("name"), GroupBy::Name);
}

}  // namespace
