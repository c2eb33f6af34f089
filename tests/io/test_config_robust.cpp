// The robust-matching parameters in YAML (and the velocity hold, which shares their weak-
// direction rule): names, round trip, and errors naming the key.
#include <gtest/gtest.h>

#include "form/error.hpp"
#include "form_io/config_yaml.hpp"

namespace form::io {
namespace {

TEST(ConfigYamlRobust, KernelAndScaleRoundTrip) {
  const std::string defaults = config_to_yaml(Config());
  EXPECT_NE(defaults.find("robust_kernel: " + robust_kernel_name(Config().robust_kernel) + "\n"), std::string::npos);
  EXPECT_NE(defaults.find("robust_scale: 0.0\n"), std::string::npos);
  for (const std::string& name : robust_kernel_names()) {
    const Config c = config_from_yaml("robust_kernel: " + name + "\nrobust_scale: 2.5\nrobust_scale_floor: 0.3\n"
                                    "robust_outlier_fraction: 0.2\nrobust_weak_ratio: 0.05\n");
    EXPECT_EQ(robust_kernel_name(c.robust_kernel), name);
    EXPECT_DOUBLE_EQ(c.robust_scale, 2.5);
    const Config back = config_from_yaml(config_to_yaml(c));
    EXPECT_EQ(back.robust_kernel, c.robust_kernel);
    EXPECT_DOUBLE_EQ(back.robust_scale, 2.5);
    EXPECT_DOUBLE_EQ(back.robust_scale_floor, 0.3);
    EXPECT_DOUBLE_EQ(back.robust_outlier_fraction, 0.2);
    EXPECT_DOUBLE_EQ(back.robust_weak_ratio, 0.05);
  }
  EXPECT_NE(defaults.find("scan_velocity_weak_ratio: 0.1\n"), std::string::npos);
  EXPECT_DOUBLE_EQ(config_from_yaml(config_to_yaml(config_from_yaml("scan_velocity_weak_ratio: 0.05\n")))
                       .scan_velocity_weak_ratio,
                   0.05);
}

TEST(ConfigYamlRobust, BadValuesNameTheKey) {
  auto message = [](const std::string& text) {
    try {
      config_from_yaml(text, "my.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("robust_kernel: tukey"),
            "my.yaml: parameter 'robust_kernel': unknown robust kernel 'tukey' (valid: none, huber, cauchy, "
            "geman_mcclure)");
  EXPECT_NE(message("robust_scale: -1").find("robust_scale must be >= 0"), std::string::npos);
  EXPECT_NE(message("robust_scale: wide").find("parameter 'robust_scale' must be a number"), std::string::npos);
  EXPECT_NE(message("robust_scale_floor: 0").find("robust_scale_floor must be > 0"), std::string::npos);
  EXPECT_NE(message("robust_outlier_fraction: 1").find("robust_outlier_fraction must be in [0, 1)"), std::string::npos);
  EXPECT_NE(message("robust_outlier_fraction: -0.1").find("robust_outlier_fraction must be in [0, 1)"),
            std::string::npos);
  EXPECT_NE(message("robust_weak_ratio: 2").find("robust_weak_ratio must be in [0, 1]"), std::string::npos);
  EXPECT_NE(message("scan_velocity_weak_ratio: -1").find("scan_velocity_weak_ratio must be in [0, 1]"),
            std::string::npos);
}

}  // namespace
}  // namespace form::io
