// Randomly damaged inputs of every reader: each must either read or throw form::Error (never
// another exception, never a crash).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "form/error.hpp"
#include "form_io/scan_source.hpp"
#include "io_test_utils.hpp"

namespace {

const std::string kData = std::string(FORM_SHARED_DIR) + "/data";

// Reads every frame; returns "ok", "error" or the unexpected exception's message.
std::string drain(const std::string& path, const form::io::SourceOptions& options) {
  try {
    auto source = form::io::open_source(path, options);
    while (source->next()) {
    }
    return "ok";
  } catch (const form::Error&) {
    return "error";
  } catch (const std::exception& e) {
    return std::string("unexpected: ") + e.what();
  }
}

// 40 damaged copies of `original`: byte flips (half of them in the first `header` bytes) and cuts.
void fuzz(const std::string& original, const std::string& ext, size_t header, const form::io::SourceOptions& options,
          size_t max_bytes = 0) {
  std::vector<std::uint8_t> bytes = form_test::read_bytes(original);
  if (max_bytes > 0 && bytes.size() > max_bytes) bytes.resize(max_bytes);
  const form_test::TempDir dir("fuzz");
  std::mt19937 rng(7);
  int errors = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<std::uint8_t> damaged = bytes;
    if (k % 4 == 3) {
      damaged.resize(std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng));
    } else {
      const int flips = std::uniform_int_distribution<int>(1, 20)(rng);
      for (int f = 0; f < flips; ++f) {
        const size_t limit = (k % 2 == 0 ? std::min(header, bytes.size()) : bytes.size()) - 1;
        damaged[std::uniform_int_distribution<size_t>(0, limit)(rng)] = static_cast<std::uint8_t>(rng());
      }
    }
    const std::string path = dir.path + "/damaged_" + std::to_string(k) + ext;
    form_test::write_bytes(path, damaged);
    const std::string result = drain(path, options);
    EXPECT_TRUE(result == "ok" || result == "error") << path << ": " << result;
    errors += result == "error" ? 1 : 0;
  }
  EXPECT_GT(errors, 5) << original;  // the cuts at least must be reported
}

TEST(CorruptInputs, KittiPcd) {
  const std::string pcd = kData + "/kitti_raw_hdl64_154seq_first100/pcd/0000000000.pcd";
  if (!std::filesystem::exists(pcd)) GTEST_SKIP() << "no fixture " << pcd;
  fuzz(pcd, ".pcd", 200, {});
}

TEST(CorruptInputs, VelodynePcap) {
  const std::string pcap = kData + "/pcap/velodyne/vlp16_50frames.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  form::io::SourceOptions options;
  options.format = "velodyne";
  fuzz(pcap, ".pcap", 2000, options, 400000);
}

TEST(CorruptInputs, OusterPcap) {
  const std::string pcap = kData + "/pcap/ouster/OS-1-32-G_v2.1.1_1024x10.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  form::io::SourceOptions options;
  options.format = "ouster";
  options.metadata = kData + "/pcap/ouster/OS-1-32-G_v2.1.1_1024x10.json";
  fuzz(pcap, ".pcap", 20000, options);
}

TEST(CorruptInputs, OusterMetadata) {
  const std::string pcap = kData + "/pcap/ouster/OS-1-32-G_v2.1.1_1024x10.pcap";
  const std::string json = kData + "/pcap/ouster/OS-1-32-G_v2.1.1_1024x10.json";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  const form_test::TempDir dir("fuzz_json");
  const std::vector<std::uint8_t> bytes = form_test::read_bytes(json);
  std::mt19937 rng(3);
  for (int k = 0; k < 30; ++k) {
    std::vector<std::uint8_t> damaged = bytes;
    if (k % 3 == 0) damaged.resize(std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng));
    else damaged[std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng)] = static_cast<std::uint8_t>("0123456789-.e,]}\" x"[rng() % 19]);
    const std::string path = dir.path + "/meta_" + std::to_string(k) + ".json";
    form_test::write_bytes(path, damaged);
    form::io::SourceOptions options;
    options.format = "ouster";
    options.metadata = path;
    const std::string result = drain(pcap, options);
    EXPECT_TRUE(result == "ok" || result == "error") << path << ": " << result;
  }
}

}  // namespace
