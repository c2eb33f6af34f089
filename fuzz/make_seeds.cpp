// Writes the fuzz seed corpora: small files of every format, from the reader tests' writers
// (tests/io/bag_writers.hpp) and from the first packets of the real captures in ../shared.
//   form_fuzz_seeds OUT_DIR [SHARED_DIR]   -> OUT_DIR/<target>/<seed files>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "form_io/config_yaml.hpp"
#include "io/bag_writers.hpp"

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;
using form::test::Layout;

namespace {

void put(const fs::path& path, const Bytes& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                               static_cast<std::streamsize>(bytes.size()));
}
void put_text(const fs::path& path, const std::string& text) { put(path, Bytes(text.begin(), text.end())); }
Bytes slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The global header and the first `packets` records of a classic pcap.
Bytes cut_pcap(const Bytes& pcap, int packets) {
  std::size_t at = 24;
  for (int k = 0; k < packets && at + 16 <= pcap.size(); ++k) {
    std::uint32_t incl = 0;
    std::memcpy(&incl, pcap.data() + at + 8, 4);
    if (at + 16 + incl > pcap.size()) break;
    at += 16 + incl;
  }
  return Bytes(pcap.begin(), pcap.begin() + static_cast<std::ptrdiff_t>(std::min(at, pcap.size())));
}

void bag_seeds(const fs::path& out) {
  const auto ros1 = form::test::cloud_topic("/points", Layout::Velodyne, 4, 16, 2, false);
  const auto cdr = form::test::cloud_topic("/points", Layout::Ouster, 4, 8, 2, true);
  const form::test::TestTopic other{"/imu", "sensor_msgs/Imu", {{1700000000000000000ull, Bytes(12, 7)}}};
  fs::create_directories(out / "ros1_bag");  // the bag writers do not create folders
  fs::create_directories(out / "mcap");
  for (const std::string c : {"none", "bz2", "lz4"}) {
    form::test::write_ros1_bag((out / "ros1_bag" / (c + ".bag")).string(), {ros1, other}, c, 1);
  }
  form::test::write_ros1_bag((out / "ros1_bag" / "unindexed.bag").string(), {ros1}, "none", 1, false);
  for (const std::string c : {"", "lz4", "zstd"}) {
    form::test::write_mcap((out / "mcap" / ("cdr_" + (c.empty() ? "none" : c) + ".mcap")).string(), {cdr, other}, c,
                           "cdr", 1);
  }
  form::test::write_mcap((out / "mcap" / "ros1_unindexed.mcap").string(), {ros1}, "", "ros1", 1, false);
  const std::string bag = (out / "tmp_ros2").string();
  form::test::write_ros2_bag(bag, {cdr});
  put(out / "ros2_db3" / "bag_0.db3", slurp(fs::path(bag) / "bag_0.db3"));
  fs::remove_all(bag);
  for (const Layout layout : {Layout::Ouster, Layout::Velodyne, Layout::Hesai, Layout::Xyz}) {
    const auto c = form::test::make_cloud(layout, 4, 8, 1700000000u, 5u, nullptr);
    Bytes a{0}, b{1};
    const Bytes r = form::test::encode_ros1(c), d = form::test::encode_cdr(c);
    a.insert(a.end(), r.begin(), r.end());
    b.insert(b.end(), d.begin(), d.end());
    const std::string name = std::to_string(static_cast<int>(layout));
    put(out / "pointcloud2" / ("ros1_" + name), a);
    put(out / "pointcloud2" / ("cdr_" + name), b);
  }
}

void pcap_seeds(const fs::path& out, const fs::path& shared) {
  const fs::path data = shared / "data" / "pcap";
  if (!fs::is_directory(data)) return;
  for (const char* name : {"vlp16_50frames.pcap", "hdl32e_first100packets.pcap"}) {
    if (fs::exists(data / "velodyne" / name)) put(out / "velodyne_pcap" / name, cut_pcap(slurp(data / "velodyne" / name), 24));
  }
  for (const auto& entry : fs::directory_iterator(data / "ouster")) {
    if (entry.path().extension() != ".pcap") continue;
    fs::path json = entry.path();
    json.replace_extension(".json");
    if (!fs::exists(json)) continue;
    const Bytes meta = slurp(json);
    put(out / "ouster_metadata" / json.filename(), meta);
    Bytes seed(4);
    const auto n = static_cast<std::uint32_t>(meta.size());
    std::memcpy(seed.data(), &n, 4);
    seed.insert(seed.end(), meta.begin(), meta.end());
    const Bytes cap = cut_pcap(slurp(entry.path()), 6);
    seed.insert(seed.end(), cap.begin(), cap.end());
    put(out / "ouster_pcap" / entry.path().filename(), seed);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: form_fuzz_seeds OUT_DIR [SHARED_DIR]\n";
    return 2;
  }
  const fs::path out = argv[1];
  bag_seeds(out);
  if (argc > 2) pcap_seeds(out, argv[2]);
  put_text(out / "config_yaml" / "default.yaml", form::io::config_to_yaml(form::Config()));
  std::cout << "seeds written to " << out.string() << "\n";
  return 0;
}
