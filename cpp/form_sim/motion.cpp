#include "form_sim/motion.hpp"

#include <cmath>
#include <numbers>

#include "form/error.hpp"
#include "form_sim/rng.hpp"

namespace form::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// `n` waves with amplitudes summing to at most `total`, frequencies in [f0, f1] Hz.
std::vector<Wave> random_waves(Rng& rng, int n, double total, double f0, double f1) {
  std::vector<Wave> waves;
  for (int i = 0; i < n; ++i) {
    waves.push_back({total / n * rng.uniform(0.5, 1.0), 2.0 * kPi * rng.uniform(f0, f1), rng.uniform(0.0, 2.0 * kPi)});
  }
  return waves;
}

// Turns of `angle_lo..angle_hi` (random sign) every `gap_lo..gap_hi` metres.
std::vector<Turn> random_turns(Rng& rng, double s_end, double gap_lo, double gap_hi, double len_lo, double len_hi,
                               double angle_lo, double angle_hi, double right_angle_share) {
  std::vector<Turn> turns;
  for (double s = rng.uniform(gap_lo, gap_hi) * 0.5 + 10.0; s < s_end; s += rng.uniform(gap_lo, gap_hi)) {
    const double angle = rng.bernoulli(right_angle_share) ? 0.5 * kPi : rng.uniform(angle_lo, angle_hi);
    const double length = rng.uniform(len_lo, len_hi);
    turns.push_back({s, length, rng.sign() * angle});
    s += length;
  }
  return turns;
}

}  // namespace

double wave_sum(const std::vector<Wave>& waves, double t) {
  double sum = 0.0;
  for (const Wave& w : waves) sum += w.amplitude * std::sin(w.omega * t + w.phase);
  return sum;
}

std::vector<std::string> motion_names() { return {"car", "handheld", "atv"}; }

Motion::Motion(const std::string& name, const std::string& scene, double duration, std::uint64_t seed) {
  Rng rng(seed, 0x6d6f74696f6eULL);  // "motion"
  const bool corridor = scene == "corridor";
  std::vector<Wiggle> wiggles;
  double s_end = 0.0;
  const auto path_length = [&](double v_max) { return v_max * duration + 200.0; };
  std::vector<Turn> turns;
  if (name == "car") {
    height_ = 1.8;
    clearance_ = 2.5;
    v_mean_ = rng.uniform(8.5, 11.5);
    speed_ = {{rng.uniform(1.0, 2.0), 2.0 * kPi * rng.uniform(0.02, 0.05), rng.uniform(0.0, 2.0 * kPi)},
              {rng.uniform(0.5, 1.0), 2.0 * kPi * rng.uniform(0.08, 0.15), rng.uniform(0.0, 2.0 * kPi)}};
    bob_ = random_waves(rng, 2, 0.01, 0.8, 2.0);
    roll_ = random_waves(rng, 2, 0.3 * kDeg, 0.3, 1.5);
    pitch_ = random_waves(rng, 2, 0.3 * kDeg, 0.3, 1.5);
    s_end = path_length(15.0);
    if (!corridor) turns = random_turns(rng, s_end, 60.0, 150.0, 35.0, 50.0, 0.3, 0.8, 0.7);
  } else if (name == "handheld") {
    height_ = 1.5;
    clearance_ = 0.8;
    v_mean_ = rng.uniform(1.2, 1.45);
    const double step_hz = rng.uniform(1.8, 2.0);
    speed_ = {{0.1, 2.0 * kPi * step_hz, 0.0}, {0.1, 2.0 * kPi * rng.uniform(0.03, 0.08), rng.uniform(0.0, 2.0 * kPi)}};
    bob_ = {{0.025, 2.0 * kPi * step_hz, 0.0}};
    sway_ = {{0.02, kPi * step_hz, 0.0}};
    roll_ = random_waves(rng, 3, 1.5 * kDeg, 0.3, 3.0);
    roll_.push_back({0.8 * kDeg, kPi * step_hz, 0.3});
    pitch_ = random_waves(rng, 3, 1.5 * kDeg, 0.3, 3.0);
    yaw_ = random_waves(rng, 3, 2.0 * kDeg, 0.05, 2.0);
    s_end = path_length(1.7);
    if (!corridor) {
      turns = random_turns(rng, s_end, 15.0, 40.0, 5.0, 10.0, 0.3, 1.2, 0.2);
      wiggles = {{0.1, rng.uniform(0.1, 0.2), rng.uniform(0.0, 2.0 * kPi)}};
    }
  } else if (name == "atv") {
    height_ = 1.3;
    clearance_ = 1.5;
    v_mean_ = rng.uniform(5.0, 6.0);
    speed_ = {{rng.uniform(0.8, 1.5), 2.0 * kPi * rng.uniform(0.03, 0.08), rng.uniform(0.0, 2.0 * kPi)}};
    bob_ = random_waves(rng, 3, 0.06, 1.0, 4.0);
    roll_ = random_waves(rng, 3, 4.0 * kDeg, 0.4, 3.0);
    pitch_ = random_waves(rng, 3, 3.0 * kDeg, 0.4, 3.0);
    yaw_ = random_waves(rng, 2, 1.0 * kDeg, 0.5, 2.0);
    s_end = path_length(8.0);
    if (!corridor) {
      turns = random_turns(rng, s_end, 30.0, 80.0, 15.0, 25.0, 0.3, 1.2, 0.1);
      wiggles = {{0.15, rng.uniform(0.04, 0.08), rng.uniform(0.0, 2.0 * kPi)}};
    }
  } else {
    throw form::Error("sim: unknown motion '" + name + "' (valid: car, handheld, atv)");
  }
  if (corridor) wiggles = {{0.01, 0.2, rng.uniform(0.0, 2.0 * kPi)}};  // nearly straight
  path_ = Path(std::move(turns), std::move(wiggles), -200.0, s_end);
}

double Motion::arc_length(double t) const {
  // Integral of v_mean + sum a sin(w t + p).
  double s = v_mean_ * t;
  for (const Wave& w : speed_) s += w.amplitude / w.omega * (std::cos(w.phase) - std::cos(w.omega * t + w.phase));
  return s;
}

double Motion::speed(double t) const { return v_mean_ + wave_sum(speed_, t); }

form::Pose Motion::pose(double t, const Terrain& terrain) const {
  const double s = arc_length(t);
  const double path_heading = path_.heading(s);
  const Eigen::Vector2d forward(std::cos(path_heading), std::sin(path_heading));
  const Eigen::Vector2d left(-forward.y(), forward.x());
  const Eigen::Vector2d xy = path_.position(s) + wave_sum(sway_, t) * left;
  const Eigen::Vector2d grad = terrain.gradient(xy.x(), xy.y());
  // Body tilt that keeps it on the slope: nose up when climbing, left side up when the ground rises to the left.
  const double pitch = -std::atan(grad.dot(forward)) + wave_sum(pitch_, t);
  const double roll = std::atan(grad.dot(left)) + wave_sum(roll_, t);
  const double yaw = path_heading + wave_sum(yaw_, t);
  form::Pose pose = form::Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() << xy.x(), xy.y(), terrain.height(xy.x(), xy.y()) + height_ + wave_sum(bob_, t);
  return pose;
}

}  // namespace form::sim
