// `form simulate`: writes a simulated LiDAR sequence with exact ground truth as a KITTI-style
// folder (see kitti_writer.hpp) plus ground_truth.tum and form_sim.txt (options and sensor grid).
#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "form/error.hpp"
#include "form_io/kitti_writer.hpp"
#include "form_io/trajectory_io.hpp"
#include "form_sim/simulator.hpp"

namespace form::cli {
namespace {

std::string join(const std::vector<std::string>& names) { return fmt::format("{}", fmt::join(names, ", ")); }

// form_sim.txt: YAML `key: value` lines, enough for a reader to rebuild the rows x cols grid:
// a point's row is its beam (elevation_deg, row 0 = top), its column
// round(spin * (azimuth - start_azimuth_deg) / 360 deg * cols) mod cols (spin +1
// counter-clockwise, -1 clockwise), and its time after the sweep start
// column / (cols * rate_hz) (0 when distortion is false). Our reader takes only rows, cols,
// elevations and distortion from it and infers spin and start from the points, as it must
// for any KITTI folder.
void write_metadata(const std::string& path, const sim::Simulator& sim) {
  const sim::SimOptions& o = sim.options();
  const sim::SensorModel& m = sim.sensor();
  std::ofstream out(path);
  if (!out) throw form::Error(path + ": cannot open for writing");
  out << "# form simulate: options and sensor grid of this sequence (YAML)\n";
  out << fmt::format("scene: {}\nsensor: {}\nmotion: {}\nseed: {}\nduration: {}\nrate_hz: {}\nscans: {}\n", o.scene,
                     o.sensor, o.motion, o.seed, o.duration, o.rate_hz, sim.num_scans());
  out << fmt::format("rows: {}\ncols: {}\nmin_range: {}\nmax_range: {}\n", m.rows, m.cols, m.min_range, m.max_range);
  out << fmt::format("distortion: {}\nnoise: {}\n", o.distortion, o.noise);
  if (o.moving_objects > 0) out << fmt::format("moving_objects: {}\n", o.moving_objects);
  if (o.outlier_rate >= 0.0) out << fmt::format("outlier_rate: {}\n", o.outlier_rate);
  out << (o.clockwise ? "spin: clockwise  # azimuth falls with the column\n"
                       : "spin: counter-clockwise  # azimuth grows with the column\n");
  out << fmt::format("start_azimuth_deg: {}  # azimuth of column 0, counter-clockwise from +x\n", o.start_azimuth_deg);
  out << "point_time: column  # column / (cols * rate_hz) after the sweep start; 0 without distortion\n";
  out << "poses: sensor  # poses.txt / ground_truth.tum: world_T_sensor at each sweep start, first = identity\n";
  out << fmt::format("elevation_deg: [{}]\n", fmt::join(m.elevation_deg, ", "));
  if (!out) throw form::Error(path + ": write failed");
}

void run(const sim::SimOptions& options, const std::string& out_dir, int progress_every) {
  if (out_dir.empty()) throw form::Error("simulate: --out is required");
  const sim::Simulator sim(options);
  const sim::SensorModel& m = sim.sensor();
  const int n = sim.num_scans();
  fmt::print("simulate: {} / {} ({}x{} @ {} Hz) / {}, seed {}, {} scans -> {}\n", options.scene, m.name, m.rows, m.cols,
             m.rate_hz, options.motion, options.seed, n, out_dir);
  io::KittiSequenceWriter writer(out_dir);
  write_metadata((std::filesystem::path(out_dir) / "form_sim.txt").string(), sim);
  io::TrajectoryWriter tum((std::filesystem::path(out_dir) / "ground_truth.tum").string(), io::TrajectoryFormat::Tum);
  const auto start = std::chrono::steady_clock::now();
  long points = 0;
  for (int i = 0; i < n; ++i) {
    const sim::SimScan s = sim.scan(i);
    writer.write(s.scan, s.stamp, s.pose);
    tum.write({s.stamp, s.pose});
    points += form::count_valid(s.scan);
    if (progress_every > 0 && ((i + 1) % progress_every == 0 || i + 1 == n)) {
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      fmt::print("simulate: {}/{} scans, {:.1f} ms/scan, {:.0f} points/scan\n", i + 1, n, ms / (i + 1),
                 double(points) / (i + 1));
    }
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Write a simulated LiDAR sequence with exact ground truth");
  auto options = std::make_shared<sim::SimOptions>();
  auto out_dir = std::make_shared<std::string>();
  auto progress = std::make_shared<int>(50);
  cmd->add_option("--scene", options->scene, "Scene: " + join(sim::scene_names()))->capture_default_str();
  cmd->add_option("--sensor", options->sensor, "Sensor: " + join(sim::sensor_names()))->capture_default_str();
  cmd->add_option("--motion", options->motion, "Motion: " + join(sim::motion_names()))->capture_default_str();
  cmd->add_option("--duration", options->duration, "Length of the sequence [s]")->capture_default_str();
  cmd->add_option("--seed", options->seed, "Random seed (same seed, same sequence)")->capture_default_str();
  cmd->add_option("--rate", options->rate_hz, "Sweeps per second (e.g. 10 or 20)")->capture_default_str();
  cmd->add_option("--cols", options->cols, "Columns per sweep (0 = the sensor's default)")->capture_default_str();
  cmd->add_flag("--no-distortion{false}", options->distortion,
                "Fire the whole sweep from the pose at its start (no motion distortion)");
  cmd->add_flag("--no-noise{false}", options->noise, "No range noise, dropouts or outliers");
  cmd->add_option("--moving-objects", options->moving_objects,
                  "Moving clutter: this many cars and pedestrians travelling beside the path, with their own "
                  "speeds (same direction or oncoming), placed at each column's firing time")
      ->capture_default_str();
  cmd->add_option("--outlier-rate", options->outlier_rate,
                  "Probability in [0, 0.5] that a return gets a random, too short range (negative = the sensor's "
                  "default, 0.001); ignored with --no-noise")
      ->capture_default_str();
  cmd->add_flag("--clockwise", options->clockwise,
                "The head turns clockwise seen from above (as Velodyne and Ouster heads do); default counter-clockwise");
  cmd->add_option("--start-azimuth", options->start_azimuth_deg,
                  "Azimuth of the sweep's first column [deg, counter-clockwise from +x, in [-360, 360]]")
      ->capture_default_str();
  cmd->add_option("-o,--out", *out_dir, "Output folder (created)")->required();
  cmd->add_option("--progress", *progress, "Print a progress line every N scans (0 = never)")->capture_default_str();
  cmd->footer(
      "Writes DIR/velodyne/NNNNNN.bin (float32 x y z intensity, valid points ring by ring from the top),\n"
      "DIR/times.txt (sweep starts), DIR/poses.txt (KITTI 3x4 ground truth, sensor poses),\n"
      "DIR/ground_truth.tum and DIR/form_sim.txt (options, rows, cols, beam elevations).\n\n"
      "Examples:\n"
      "  form simulate --scene urban --sensor hdl64 --motion car --duration 30 --seed 1 --out sim/urban\n"
      "  form simulate --scene corridor --sensor os0-128 --motion handheld --duration 60 --out sim/corridor\n"
      "  form simulate --scene forest --sensor vlp16 --motion atv --rate 20 --cols 900 --out sim/forest\n"
      "  form simulate --scene campus --sensor pandarxt32 --motion handheld --no-distortion --no-noise --out sim/ideal\n"
      "  form simulate --scene urban --sensor hdl64 --motion car --duration 15 --moving-objects 30 --outlier-rate 0.02 "
      "--out sim/clutter");
  cmd->callback([options, out_dir, progress] { run(*options, *out_dir, *progress); });
}

}  // namespace form::cli
