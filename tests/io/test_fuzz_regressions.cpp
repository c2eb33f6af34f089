// Replays the fuzzing inputs kept in the repository through the same code the libFuzzer targets
// run (fuzz/fuzz_targets.hpp): fuzz/corpus/<target>/ (valid seeds: each must be accepted) and
// fuzz/regressions/<target>/ (inputs that once crashed, hung or misbehaved: each must now end
// with frames or a form::Error, nothing else).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "../../fuzz/fuzz_targets.hpp"
#include "io/io_test_utils.hpp"

namespace {

namespace fs = std::filesystem;
using Target = std::function<bool(const std::uint8_t*, std::size_t)>;

const std::map<std::string, Target>& targets() {
  static const std::map<std::string, Target> all = {
      {"pcd", form_fuzz::fuzz_pcd},
      {"ply", form_fuzz::fuzz_ply},
      {"kitti_bin", form_fuzz::fuzz_kitti_bin},
      {"ros1_bag", form_fuzz::fuzz_ros1_bag},
      {"ros2_db3", form_fuzz::fuzz_ros2_db3},
      {"mcap", form_fuzz::fuzz_mcap},
      {"velodyne_pcap", form_fuzz::fuzz_velodyne_pcap},
      {"pointcloud2", form_fuzz::fuzz_pointcloud2},
      {"ouster_metadata", form_fuzz::fuzz_ouster_metadata},
      {"ouster_pcap", form_fuzz::fuzz_ouster_pcap},
      {"config_yaml", form_fuzz::fuzz_config_yaml},
      {"trajectory", form_fuzz::fuzz_trajectory},
  };
  return all;
}

const fs::path kFuzzDir = fs::path(__FILE__).parent_path().parent_path().parent_path() / "fuzz";

// Runs every file of kFuzzDir/<kind>/<target>/; returns how many were accepted and run.
std::pair<int, int> replay(const std::string& kind, const std::string& target) {
  int accepted = 0, total = 0;
  const fs::path dir = kFuzzDir / kind / target;
  if (!fs::is_directory(dir)) return {0, 0};
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::vector<std::uint8_t> bytes = form_test::read_bytes(entry.path().string());
    SCOPED_TRACE(entry.path().string());
    bool ok = false;
    EXPECT_NO_THROW(ok = targets().at(target)(bytes.data(), bytes.size()));
    accepted += ok;
    ++total;
    if (kind == "corpus") {
      EXPECT_TRUE(ok) << "a committed seed must be a valid input";
    }
  }
  return {accepted, total};
}

TEST(FuzzRegressions, EveryTargetFolderIsKnown) {
  ASSERT_TRUE(fs::is_directory(kFuzzDir)) << kFuzzDir;
  for (const std::string kind : {"corpus", "regressions"}) {
    if (!fs::is_directory(kFuzzDir / kind)) continue;
    for (const auto& entry : fs::directory_iterator(kFuzzDir / kind)) {
      if (entry.is_directory()) {
        EXPECT_TRUE(targets().count(entry.path().filename().string())) << entry.path();
      }
    }
  }
}

TEST(FuzzRegressions, CommittedSeedsAreAccepted) {
  int total = 0;
  for (const auto& [name, target] : targets()) total += replay("corpus", name).second;
  EXPECT_GE(total, 10);
}

TEST(FuzzRegressions, PastFindingsNoLongerCrash) {
  for (const auto& [name, target] : targets()) (void)replay("regressions", name);
}

}  // namespace
