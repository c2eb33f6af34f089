// The Ouster OS-1-128 low-bandwidth capture (3 frames, moving) registered by form::Estimator:
// the relative motion between frames must agree with the 3 reference poses shipped with it
// (KITTI 3x4 world_T_sensor, first = identity; they agree with the Ouster sensor frame our
// reader outputs: x forward, the capture moves about 0.25 m along +x per frame).
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "form/estimator.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/scan_source.hpp"

namespace {

const std::string kDir = std::string(FORM_SHARED_DIR) + "/data/pcap/ouster/";
const std::string kPcap = kDir + "OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
const std::string kPoses = kDir + "OS-1-128_v2.3.0_1024x10_lb_n3_poses_kitti.txt";

double angle_deg(const form::Pose& t) { return form::so3_log(t.linear()).norm() * 180.0 / 3.14159265358979323846; }

TEST(OusterRegistration, RelativeMotionMatchesReferencePoses) {
  if (!std::filesystem::is_regular_file(kPcap) || !std::filesystem::is_regular_file(kPoses)) {
    GTEST_SKIP() << "no capture at " << kPcap;
  }
  const std::vector<form::Pose> reference = form::io::read_kitti_poses(kPoses);
  ASSERT_EQ(reference.size(), 3u);
  form::io::SourceOptions options;
  options.format = "ouster";
  auto source = form::io::open_source(kPcap, options);
  form::Estimator estimator;  // default Config
  std::vector<form::Pose> estimate;
  while (auto frame = source->next()) estimate.push_back(estimator.register_scan(frame->scan, frame->stamp));
  ASSERT_EQ(estimate.size(), 3u);
  for (size_t i = 1; i < estimate.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const form::Pose want = reference[j].inverse() * reference[i];
      const form::Pose got = estimate[j].inverse() * estimate[i];
      const form::Pose error = want.inverse() * got;
      const double dt = error.translation().norm(), dr = angle_deg(error);
      std::cout << "frames " << j << " -> " << i << ": reference moves " << want.translation().transpose() << " m, "
                << angle_deg(want) << " deg; estimate " << got.translation().transpose() << " m, " << angle_deg(got)
                << " deg; error " << dt << " m, " << dr << " deg\n";
      // Measured: 2.4 cm / 0.08 deg (0 -> 1), 0.8 cm / 0.12 deg (0 -> 2), 1.9 cm / 0.05 deg
      // (1 -> 2) for steps of 0.25 m; the bounds leave a margin. A frame flip (lidar vs
      // sensor frame) would be off by twice the step.
      EXPECT_LT(dt, 0.06) << j << " -> " << i;
      EXPECT_LT(dr, 0.4) << j << " -> " << i;
    }
  }
}

}  // namespace
