// evaluate(), run classification and the table / CSV / JSON output.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "form/error.hpp"
#include "form_eval/report.hpp"

namespace {

using form::io::Trajectory;

Trajectory straight(double scale, int count) {
  Trajectory t;
  for (int k = 0; k < count; ++k) {
    form::Pose p = form::Pose::Identity();
    p.translation() = Eigen::Vector3d(scale * k, 0, 0);
    t.push_back({0.1 * k, p});
  }
  return t;
}

TEST(Classify, PaperRules) {
  using form::eval::classify;
  using form::eval::RunStatus;
  EXPECT_EQ(classify(true, 0.4, 9.6, 10.0), RunStatus::Ok);
  EXPECT_EQ(classify(true, 0.4, 9.5, 10.0), RunStatus::Ok);  // not below 10 - 0.5
  EXPECT_EQ(classify(true, 0.4, 9.49, 10.0), RunStatus::Slow);
  EXPECT_EQ(classify(true, 0.4, 19.4, 20.0), RunStatus::Slow);  // CU-Multi runs at 20 Hz
  EXPECT_EQ(classify(false, 0.4, 50.0, 10.0), RunStatus::Failed);
  EXPECT_EQ(classify(true, std::nan(""), 50.0, 10.0), RunStatus::Failed);
  EXPECT_EQ(form::eval::to_string(RunStatus::Slow), "slow");
  EXPECT_EQ(form::eval::to_string(RunStatus::Failed), "failed");
  EXPECT_EQ(form::eval::to_string(RunStatus::Ok), "ok");
}

TEST(Evaluate, StraightLineWithScaleDrift) {
  const auto r = form::eval::evaluate("est", straight(1.0, 41), straight(1.1, 41), {1.0, 30.0});
  EXPECT_EQ(r.num_poses, 41u);
  EXPECT_EQ(r.num_matched, 41u);
  ASSERT_EQ(r.rte.size(), 2u);
  EXPECT_NEAR(r.rte[0].trans_rmse_m, 0.1, 1e-9);
  EXPECT_EQ(r.rte[0].num_windows, 40);
  EXPECT_NEAR(r.rte[1].trans_rmse_m, 3.0, 1e-9);
  EXPECT_EQ(r.rte[1].num_windows, 11);  // starts 0..10 reach 30 m within 40 m
  // First-pose ATE: 0.1 k, k = 0..40: RMS = 0.1 sqrt(sum k^2 / 41) = 0.1 sqrt(22140 / 41).
  EXPECT_NEAR(r.ate_first.trans_rmse_m, 0.1 * std::sqrt(540.0), 1e-9);
  EXPECT_LT(r.ate_se3.trans_rmse_m, r.ate_first.trans_rmse_m);

  const auto limited = form::eval::evaluate("est", straight(1.0, 41), straight(1.1, 41), {1.0}, 11);
  EXPECT_EQ(limited.num_matched, 11u);
  EXPECT_EQ(limited.rte[0].num_windows, 10);
}

TEST(Output, CsvJsonTable) {
  auto r = form::eval::evaluate("run,a", straight(1.0, 11), straight(1.0, 11), {1.0, 30.0});
  const std::string csv = form::eval::to_csv({r});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "name,poses,matched,max_abs_dt,RTEt_1m,RTEr_1m,windows_1m,RTEt_30m,RTEr_30m,windows_30m,"
            "ATEt,ATEr,ATEt_se3,ATEr_se3,hz,status");
  // Exact estimate: zeros; no 30 m window: empty fields; quoted name.
  EXPECT_NE(csv.find("\"run,a\",11,11,0,0,0,10,,,0,"), std::string::npos) << csv;

  const std::string json = form::eval::to_json({r});
  EXPECT_NE(json.find("\"name\": \"run,a\""), std::string::npos);
  EXPECT_NE(json.find("{\"window_m\": 30, \"trans_m\": null, \"rot_deg\": null, \"windows\": 0}"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"hz\": null, \"status\": null"), std::string::npos);

  r.hz = 12.25;
  r.status = "ok";
  const std::string table = form::eval::to_table({r});
  EXPECT_NE(table.find("RTEt_1m [m]"), std::string::npos);
  EXPECT_NE(table.find("RTEr_30m [deg]"), std::string::npos);
  EXPECT_NE(table.find("nan"), std::string::npos);
  EXPECT_NE(table.find("12.2"), std::string::npos);
  EXPECT_NE(table.find("0.000"), std::string::npos);
  EXPECT_EQ(form::eval::window_label(1.0), "1");
  EXPECT_EQ(form::eval::window_label(0.5), "0.5");

  auto other = form::eval::evaluate("b", straight(1.0, 11), straight(1.0, 11), {2.0});
  EXPECT_THROW(form::eval::to_table({r, other}), form::Error);
}

}  // namespace
