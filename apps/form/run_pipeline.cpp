#include "run_pipeline.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>
#include <map>
#include <memory>

#include "form/error.hpp"
#include "form_io/config_yaml.hpp"
#include "form_io/covariance_io.hpp"
#include "form_io/map_writer.hpp"
#include "progress.hpp"

namespace form::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Scans leave the window out of order (keyscans stay longer), so smoothed poses are held
// until every earlier scan has left, then written in stamp order.
class SmoothedWriter {
 public:
  SmoothedWriter(io::TrajectoryWriter* writer, io::CovarianceWriter* cov, io::Trajectory* out)
      : writer_(writer), cov_(cov), out_(out) {}
  void add(const SmoothedPose& p) { pending_[p.scan] = p; }
  void flush_ready(int next_scan) {
    while (next_ < next_scan) {
      const auto it = pending_.find(next_);
      if (it == pending_.end()) break;
      emit(it->second);
      pending_.erase(it);
      ++next_;
    }
  }
  void flush_all() {
    for (const auto& [scan, p] : pending_) emit(p);
    pending_.clear();
  }

 private:
  void emit(const SmoothedPose& p) {
    out_->push_back({p.stamp, p.pose});
    if (writer_ != nullptr) writer_->write({p.stamp, p.pose});
    if (cov_ != nullptr) cov_->write(p.stamp, p.covariance);
  }
  io::TrajectoryWriter* writer_;
  io::CovarianceWriter* cov_;
  io::Trajectory* out_;
  std::map<int, SmoothedPose> pending_;
  int next_ = 0;
};

const char* kStatsHeader =
    "scan,stamp,planar_features,point_features,planar_matches,point_matches,icp_iterations,window_size,"
    "keyscans,map_points,ms_extract,ms_map,ms_match,ms_semilinear,ms_full,ms_marginalize,ms_total,"
    "semilinear_lm_iterations,full_lm_iterations,ms_normals,feature_fraction,icp_budget_stop,late,lm_budget_cap,"
    "ms_covariance,icp_cycles,velocity_estimated,keyscan_budget_cap,lm_budget_stop,linked_sweeps\n";

std::string stats_line(const ScanStats& s) {
  return fmt::format("{},{:.9f},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{},{:.3f},{:.3f},{},{},{},"
                     "{:.3f},{},{},{},{},{}\n",
                     s.scan,
                     s.stamp, s.planar_features, s.point_features, s.planar_matches, s.point_matches,
                     s.icp_iterations, s.window_size, s.keyscans, s.map_points, s.ms_extract, s.ms_map, s.ms_match,
                     s.ms_semilinear, s.ms_full, s.ms_marginalize, s.ms_total, s.semilinear_lm_iterations,
                     s.full_lm_iterations, s.ms_normals, s.feature_fraction, int(s.icp_budget_stop), int(s.late),
                     int(s.lm_budget_cap), s.ms_covariance, s.icp_cycles, int(s.velocity_estimated),
                     s.keyscan_budget_cap, int(s.lm_budget_stop), s.linked_sweeps);
}

}  // namespace

std::string trajectory_file(const std::string& kind, io::TrajectoryFormat format) {
  const char* ext = format == io::TrajectoryFormat::Tum ? "tum" : format == io::TrajectoryFormat::Kitti ? "txt" : "csv";
  return fmt::format("poses_{}.{}", kind, ext);
}

RunResult run_odometry(const FrameSource& next, std::optional<size_t> total, const form::Config& config,
                       const Outputs& outputs, bool quiet, const std::string& label, const std::atomic<bool>* stop) {
  RunResult result;
  const auto wall0 = Clock::now();
  namespace fs = std::filesystem;
  std::unique_ptr<io::TrajectoryWriter> causal_writer, smoothed_writer;
  std::unique_ptr<io::CovarianceWriter> causal_cov, smoothed_cov;  // with compute_covariance
  std::ofstream stats;
  if (!outputs.dir.empty()) {
    std::error_code ec;
    fs::create_directories(outputs.dir, ec);
    if (ec) throw Error(outputs.dir + ": cannot create output folder: " + ec.message());
    io::save_config((fs::path(outputs.dir) / "config.yaml").string(), config);
    causal_writer = std::make_unique<io::TrajectoryWriter>(
        (fs::path(outputs.dir) / trajectory_file("causal", outputs.format)).string(), outputs.format);
    smoothed_writer = std::make_unique<io::TrajectoryWriter>(
        (fs::path(outputs.dir) / trajectory_file("smoothed", outputs.format)).string(), outputs.format);
    if (config.compute_covariance) {
      causal_cov = std::make_unique<io::CovarianceWriter>((fs::path(outputs.dir) / "poses_causal_cov.csv").string());
      smoothed_cov = std::make_unique<io::CovarianceWriter>((fs::path(outputs.dir) / "poses_smoothed_cov.csv").string());
    }
    const std::string stats_path = (fs::path(outputs.dir) / "stats.csv").string();
    stats.open(stats_path);
    if (!stats) throw Error(stats_path + ": cannot write");
    stats << kStatsHeader << std::flush;
  }

  Estimator estimator(config);
  SmoothedWriter smoothed(smoothed_writer.get(), smoothed_cov.get(), &result.smoothed);
  Progress progress(label, total, quiet);
  double planar = 0, point = 0;
  int next_scan = 0;  // estimator scan ids count registered scans only
  std::exception_ptr read_error;
  // When a core is left over by the estimator's threads, the next frame is read (decoded,
  // organized) on it while this one registers: reading a KITTI scan takes about as long as
  // registering it with one thread. Without a spare core the two would only slow each other.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const bool read_ahead = config.num_threads > 0 && static_cast<unsigned>(config.num_threads) < cores;
  const std::launch policy = read_ahead ? std::launch::async : std::launch::deferred;
  std::future<std::optional<io::Frame>> ahead = std::async(policy, next);
  while (true) {
    if (stop != nullptr && stop->load()) {
      result.interrupted = true;
      break;
    }
    std::optional<io::Frame> frame;
    try {
      frame = ahead.get();
    } catch (const io::EmptyScan& e) {  // readable but empty: skipped like a rejected scan
      ++result.skipped;
      if (!quiet) fmt::print(stderr, "\nform: warning: scan {} skipped: {}\n", e.index, e.what());
      progress.update(result.scans + result.skipped, result.hz());
      ahead = std::async(policy, next);
      continue;
    } catch (const form::Error&) {
      // Unreadable data ends the stream: finish the outputs of the scans read so far, then report.
      read_error = std::current_exception();
      break;
    }
    if (!frame) break;
    ahead = std::async(policy, next);
    const auto t0 = Clock::now();
    try {
      const Pose pose = estimator.register_scan(frame->scan, frame->stamp);
      result.compute_s += std::chrono::duration<double>(Clock::now() - t0).count();
      ++result.scans;
      ++next_scan;
      result.causal.push_back({frame->stamp, pose});
      if (causal_writer) causal_writer->write({frame->stamp, pose});
      if (causal_cov) causal_cov->write(frame->stamp, estimator.current_covariance());
      const ScanStats& s = estimator.last_stats();
      planar += s.planar_features;
      point += s.point_features;
      if (stats.is_open()) stats << stats_line(s) << std::flush;
      for (const SmoothedPose& p : estimator.pop_smoothed()) smoothed.add(p);
      smoothed.flush_ready(next_scan);
    } catch (const form::Error& e) {
      ++result.skipped;
      if (!quiet) fmt::print(stderr, "\nform: warning: scan {} ({}) skipped: {}\n", frame->index, frame->origin, e.what());
    }
    progress.update(result.scans + result.skipped, result.hz());
  }
  progress.finish();
  for (const SmoothedPose& p : estimator.pop_smoothed()) smoothed.add(p);
  for (const SmoothedPose& p : estimator.window_poses()) smoothed.add(p);
  smoothed.flush_all();
  if (!outputs.dir.empty() && result.scans > 0) {
    if (outputs.format == io::TrajectoryFormat::Kitti) {
      io::write_kitti_times((fs::path(outputs.dir) / "times_causal.txt").string(), result.causal);
      io::write_kitti_times((fs::path(outputs.dir) / "times_smoothed.txt").string(), result.smoothed);
    }
    if (outputs.map) io::write_map_ply((fs::path(outputs.dir) / "map.ply").string(), estimator.world_map());
    if (outputs.keypoints) {
      std::vector<MapPoint> kp;
      const Features& f = estimator.last_features();
      const Pose& X = estimator.current_pose();
      for (const auto& p : f.planar_points) kp.push_back({X * p, estimator.num_scans() - 1, FeatureType::Planar});
      for (const auto& p : f.point_points) kp.push_back({X * p, estimator.num_scans() - 1, FeatureType::Point});
      io::write_map_ply((fs::path(outputs.dir) / "keypoints.ply").string(), kp);
    }
  }
  if (result.scans > 0) {
    result.planar_per_scan = planar / static_cast<double>(result.scans);
    result.point_per_scan = point / static_cast<double>(result.scans);
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  if (read_error) std::rethrow_exception(read_error);
  return result;
}

}  // namespace form::cli
