#include <gtest/gtest.h>

#include "form/error.hpp"
#include "form_io/config_yaml.hpp"

namespace form::io {
namespace {

TEST(ConfigYaml, DefaultsRoundTrip) {
  const Config c;
  const Config back = config_from_yaml(config_to_yaml(c));
  EXPECT_EQ(config_to_yaml(back), config_to_yaml(c));
  EXPECT_NE(config_to_yaml(c).find("max_dist_matching: 0.8\n"), std::string::npos);
  EXPECT_NE(config_to_yaml(c).find("planar_threshold: 1.0\n"), std::string::npos);
}

TEST(ConfigYaml, OverridesAndRoundTripsChangedValues) {
  const Config c = config_from_yaml(
      "neighbor_points: 4\nplanar_threshold: 0.5\ndisable_smoothing: true\nnum_threads: 2\n");
  EXPECT_EQ(c.neighbor_points, 4);
  EXPECT_DOUBLE_EQ(c.planar_threshold, 0.5);
  EXPECT_TRUE(c.disable_smoothing);
  EXPECT_EQ(c.num_threads, 2);
  EXPECT_EQ(c.num_sectors, Config().num_sectors);
  const Config back = config_from_yaml(config_to_yaml(c));
  EXPECT_EQ(back.neighbor_points, 4);
  EXPECT_TRUE(back.disable_smoothing);
  EXPECT_DOUBLE_EQ(back.planar_threshold, 0.5);
}

TEST(ConfigYaml, TimeBudgetKey) {
  EXPECT_EQ(Config().time_budget_ms, 0.0);  // off by default
  EXPECT_NE(config_to_yaml(Config()).find("\ntime_budget_ms: 0.0\n"), std::string::npos);
  const Config c = config_from_yaml("time_budget_ms: 60\n");
  EXPECT_DOUBLE_EQ(c.time_budget_ms, 60.0);
  EXPECT_DOUBLE_EQ(config_from_yaml(config_to_yaml(c)).time_budget_ms, 60.0);
  EXPECT_NE(config_to_yaml(Config()).find("\ntime_budget_spread: 1.5\n"), std::string::npos);
  EXPECT_DOUBLE_EQ(config_from_yaml("time_budget_spread: 0\n").time_budget_spread, 0.0);
}

TEST(ConfigYaml, ErrorsNameTheKey) {
  auto message = [](const std::string& text) {
    try {
      config_from_yaml(text, "my.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("nieghbor_points: 3"), "my.yaml: unknown parameter 'nieghbor_points' (see `form config`)");
  EXPECT_EQ(message("neighbor_points: 2.5"), "my.yaml: parameter 'neighbor_points' must be an integer, got '2.5'");
  EXPECT_EQ(message("disable_smoothing: maybe"), "my.yaml: parameter 'disable_smoothing' must be true or false, got 'maybe'");
  EXPECT_EQ(message("radius: [1, 2]"), "my.yaml: parameter 'radius' must be a single value");
  EXPECT_NE(message("max_dist_matching: -1").find("max_dist_matching"), std::string::npos);
  EXPECT_NE(message("a: [").find("not valid YAML"), std::string::npos);
  EXPECT_EQ(message("time_budget_ms: -5"), "my.yaml: invalid config: time_budget_ms must be >= 0 ms (0 = off)");
  EXPECT_THROW(load_config("/nonexistent/x.yaml"), Error);
}

TEST(ConfigYaml, EmptyFileKeepsDefaults) {
  EXPECT_EQ(config_to_yaml(config_from_yaml("")), config_to_yaml(Config()));
  EXPECT_EQ(config_to_yaml(config_from_yaml("# only a comment\n")), config_to_yaml(Config()));
}

}  // namespace
}  // namespace form::io
