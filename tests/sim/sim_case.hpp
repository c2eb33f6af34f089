#pragma once
// The simulator options of a test sequence, in one call (shared by the simulation tests).
#include "form_sim/simulator.hpp"

namespace form::sim {

inline SimOptions sim_case(const char* scene, const char* sensor, const char* motion, double duration,
                           unsigned seed = 1) {
  SimOptions o;
  o.scene = scene;
  o.sensor = sensor;
  o.motion = motion;
  o.duration = duration;
  o.seed = seed;
  return o;
}

}  // namespace form::sim
