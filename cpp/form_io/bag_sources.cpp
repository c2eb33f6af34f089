// ScanSources over ROS 1 bags, ROS 2 bags and MCAP files: pick the PointCloud2
// topic, decode each message and organize it into a Frame.
#include "form_io/bag_sources.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <vector>

#include "form/error.hpp"
#include "form_io/cdr.hpp"
#include "form_io/mcap_reader.hpp"
#include "form_io/organize.hpp"
#include "form_io/pointcloud2.hpp"
#include "form_io/ros1_bag.hpp"
#include "form_io/ros2_bag.hpp"

namespace form::io {
namespace {

std::string join_topics(const std::vector<BagTopic>& topics, bool pointcloud_only) {
  std::string s;
  for (const BagTopic& t : topics) {
    if (pointcloud_only && !is_pointcloud2_type(t.type)) continue;
    s += (s.empty() ? "" : ", ") + t.name;
    if (!pointcloud_only) s += " [" + t.type + "]";
  }
  return s.empty() ? "none" : s;
}

// `wanted` may differ from the stored name by a leading '/' (ROS 2 topics often lack it).
bool same_topic(const std::string& a, const std::string& b) {
  auto strip = [](const std::string& s) { return s.empty() || s[0] != '/' ? s : s.substr(1); };
  return strip(a) == strip(b);
}

}  // namespace

std::string choose_pointcloud_topic(const std::vector<BagTopic>& topics, const std::string& wanted,
                                    const std::string& file) {
  if (!wanted.empty()) {
    for (const BagTopic& t : topics) {
      if (!same_topic(t.name, wanted)) continue;
      if (!is_pointcloud2_type(t.type)) {
        throw Error(file + ": topic " + t.name + " is " + t.type + ", not sensor_msgs/PointCloud2");
      }
      return t.name;
    }
    throw Error(file + ": no topic " + wanted + " (PointCloud2 topics: " + join_topics(topics, true) + ")");
  }
  std::vector<std::string> clouds;
  for (const BagTopic& t : topics)
    if (is_pointcloud2_type(t.type)) clouds.push_back(t.name);
  if (clouds.empty()) {
    throw Error("no sensor_msgs/PointCloud2 topic in " + file + " (topics: " + join_topics(topics, false) + ")");
  }
  if (clouds.size() > 1) {  // topics declared but never published do not count
    std::vector<std::string> used;
    for (const BagTopic& t : topics)
      if (is_pointcloud2_type(t.type) && t.count > 0) used.push_back(t.name);
    if (used.size() == 1) return used.front();
    throw Error(file + ": several PointCloud2 topics (" + join_topics(topics, true) + "); choose one with --topic");
  }
  return clouds.front();
}

namespace {

// A folder of bag files (split recordings, or lidar and IMU in separate bags) read as
// one: topics merged, files taken in the order of their first message on the topic.
template <typename Reader>
class SplitBag {
 public:
  SplitBag(const std::string& folder, const std::string& ext) : path_(folder) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(folder))
      if (e.is_regular_file() && e.path().extension() == ext) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw Error(folder + ": no " + ext + " files in the folder");
    for (const std::string& f : files) parts_.push_back(std::make_unique<Reader>(f));
  }
  const std::string& path() const { return path_; }
  std::vector<BagTopic> topics() const {
    std::vector<BagTopic> all;
    for (const auto& p : parts_) {
      for (const BagTopic& t : p->topics()) {
        auto it = std::find_if(all.begin(), all.end(), [&](const BagTopic& a) { return a.name == t.name; });
        if (it == all.end()) all.push_back(t);
        else it->count += t.count;
      }
    }
    std::sort(all.begin(), all.end(), [](const BagTopic& a, const BagTopic& b) { return a.name < b.name; });
    return all;
  }
  void select(const std::string& topic) {
    for (auto& p : parts_) p->select(topic);
    std::stable_sort(parts_.begin(), parts_.end(), [](const auto& a, const auto& b) { return a->first_time() < b->first_time(); });
    part_ = 0;
  }
  bool next(BagMessage& m) {
    for (; part_ < parts_.size(); ++part_)
      if (parts_[part_]->next(m)) return true;
    return false;
  }
  std::size_t selected_count() const {
    std::size_t n = 0;
    for (const auto& p : parts_) n += p->selected_count();
    return n;
  }

 private:
  std::string path_;
  std::vector<std::unique_ptr<Reader>> parts_;
  std::size_t part_ = 0;
};

template <typename Reader>
class BagScanSource : public ScanSource {
 public:
  // `open` makes a reader of the recording; a second one peeks at the first sweeps.
  BagScanSource(const std::function<std::unique_ptr<Reader>()>& open, const SourceOptions& options, std::string kind)
      : reader_(open()), organize_(organize_options(options)), kind_(std::move(kind)) {
    topic_ = choose_pointcloud_topic(reader_->topics(), options.topic, reader_->path());
    reader_->select(topic_);
    peek_at_first_sweeps(open, options.rate_hz <= 0.0);
  }

  std::optional<Frame> next() override {
    BagMessage m;
    if (!reader_->next(m)) return std::nullopt;
    const PointCloud2 cloud = m.encoding == MessageEncoding::Cdr ? decode_cdr_pointcloud2(m.data, m.size, m.origin)
                                                                 : decode_ros1_pointcloud2(m.data, m.size, m.origin);
    RawCloud raw = to_raw_cloud(cloud, m.origin);
    const bool unorganized = raw.cols <= 0 && raw.column.empty();
    Frame frame = make_frame(std::move(raw), organize_, index_++);
    // Columns inferred from the first sweep hold for the recording, so every scan has one grid.
    if (unorganized && organize_.cols <= 0) organize_.cols = frame.scan.cols;
    frame.origin = m.origin;
    return frame;
  }

  std::string description() const override {
    return kind_ + " " + reader_->path() + ", topic " + topic_ + " (" + std::to_string(reader_->selected_count()) +
           " scans)";
  }
  std::optional<size_t> size_hint() const override { return reader_->selected_count(); }

 private:
  // A second reader looks at the first 8 sweeps, for what one sweep cannot tell:
  // - the sweep rate (without --rate), from the median spacing of their stamps: point times
  //   taken from the azimuth span one period, and 10 Hz assumed for a 20 Hz sensor would
  //   deskew every sweep twice over;
  // - the row count of clouds without rings, organized layout or beam table: their scanlines
  //   are recovered one by one, and a sweep whose top beam saw only sky has one less (its scan
  //   would be skipped for its grid); the most found, rounded up to a sensor's beam count
  //   (likely_beam_count: beams that return only later need their rows), fixes it, missing
  //   ones become empty rows.
  // Unreadable messages are left for next() to report.
  void peek_at_first_sweeps(const std::function<std::unique_ptr<Reader>()>& open, bool infer_rate) {
    std::vector<double> stamps;
    int rows = 0;
    bool rows_known = organize_.rows > 0;
    try {
      std::unique_ptr<Reader> peek = open();
      peek->select(topic_);
      BagMessage m;
      for (int k = 0; k < 8 && peek->next(m); ++k) {
        const PointCloud2 cloud = m.encoding == MessageEncoding::Cdr ? decode_cdr_pointcloud2(m.data, m.size, m.origin)
                                                                     : decode_ros1_pointcloud2(m.data, m.size, m.origin);
        stamps.push_back(cloud.stamp);
        if (rows_known) continue;
        const int found = recovered_scanlines(to_raw_cloud(cloud, m.origin), organize_);
        rows_known = found < 0;  // the clouds carry their rows
        rows = std::max(rows, found);
      }
    } catch (const form::Error&) {
      // Reported by next() when the run reaches it.
    }
    if (!rows_known && rows > 0) organize_.rows = likely_beam_count(rows);
    if (infer_rate) {
      std::vector<double> gaps;
      for (size_t k = 1; k < stamps.size(); ++k) {
        if (stamps[k] > stamps[k - 1]) gaps.push_back(stamps[k] - stamps[k - 1]);
      }
      if (!gaps.empty()) {
        std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
        const double rate = 1.0 / gaps[gaps.size() / 2];
        if (rate >= 1.0 && rate <= 100.0) organize_.rate_hz = rate;
      }
    }
  }

  std::unique_ptr<Reader> reader_;
  OrganizeOptions organize_;
  std::string kind_;
  std::string topic_;
  int index_ = 0;
};

}  // namespace

std::unique_ptr<ScanSource> open_rosbag_source(const std::string& path, const SourceOptions& options) {
  if (std::filesystem::is_directory(path)) {
    return std::make_unique<BagScanSource<SplitBag<Ros1Bag>>>(
        [&] { return std::make_unique<SplitBag<Ros1Bag>>(path, ".bag"); }, options, "ROS 1 bags");
  }
  return std::make_unique<BagScanSource<Ros1Bag>>([&] { return std::make_unique<Ros1Bag>(path); }, options, "ROS 1 bag");
}

std::unique_ptr<ScanSource> open_ros2_source(const std::string& path, const SourceOptions& options) {
  return std::make_unique<BagScanSource<Ros2Bag>>([&] { return std::make_unique<Ros2Bag>(path); }, options, "ROS 2 bag");
}

std::unique_ptr<ScanSource> open_mcap_source(const std::string& path, const SourceOptions& options) {
  if (std::filesystem::is_directory(path)) {
    return std::make_unique<BagScanSource<SplitBag<McapReader>>>(
        [&] { return std::make_unique<SplitBag<McapReader>>(path, ".mcap"); }, options, "MCAP files");
  }
  return std::make_unique<BagScanSource<McapReader>>([&] { return std::make_unique<McapReader>(path); }, options,
                                                     "MCAP file");
}

}  // namespace form::io
