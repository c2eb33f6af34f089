// Indoor corridor: straight along +x, flat floor and ceiling, plain walls broken only by
// doors (closed, recessed) and a few open side rooms. Long stretches constrain nothing
// along the axis, which is the point: it is the degenerate case for LiDAR odometry.
#include <algorithm>

#include "form_sim/scene_builder.hpp"

namespace form::sim {

void populate_corridor(SceneBuilder& b, Rng& rng, double width) {
  const double x0 = b.region().s_begin - 15.0, x1 = b.region().s_end + 15.0;
  const double height = 3.0, wall = 0.2, outer = 0.5 * width + 7.5;
  const double inner = 0.5 * width;
  // Box spanning [xa, xb] x [ya, yb] x [za, zb].
  const auto box = [](double xa, double xb, double ya, double yb, double za, double zb) {
    return make_box({0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (za + zb)},
                    {0.5 * std::abs(xb - xa), 0.5 * std::abs(yb - ya), 0.5 * std::abs(zb - za)});
  };
  // Ceiling and end walls close the space; they span the path, so they skip the clearance check.
  b.add_unchecked(box(x0 - 1.0, x1 + 1.0, -outer, outer, height, height + 0.3));
  b.add_unchecked(box(x0 - wall, x0, -outer, outer, -0.5, height + 0.1));
  b.add_unchecked(box(x1, x1 + wall, -outer, outer, -0.5, height + 0.1));

  for (const double side : {1.0, -1.0}) {
    const double face = side * inner, back = side * (inner + wall);  // corridor-side and room-side faces
    double x = x0;
    double min_segment = 2.0;
    while (x < x1) {
      const double seg_end = std::min(x1, x + rng.uniform(min_segment, std::max(min_segment, 12.0)));
      b.add({box(x, seg_end, face, back, -0.5, height + 0.1)});
      x = seg_end;
      if (x >= x1 - 2.0) continue;
      const double door = rng.uniform(0.9, 1.2), cx = x + 0.5 * door;
      b.add({box(x, x + door, face, back, 2.1, height + 0.1)});  // lintel
      min_segment = 2.0;
      if (rng.bernoulli(0.65)) {
        b.add({box(x - 0.05, x + door + 0.05, back, back + side * 0.05, -0.5, 2.1)});  // closed door, recessed
      } else {
        const double depth = rng.uniform(3.0, 6.0), half = 0.5 * rng.uniform(3.0, 6.0);
        const double far = back + side * depth;
        b.add({box(cx - half, cx + half, far, far + side * wall, -0.5, height + 0.1)});
        b.add({box(cx - half - wall, cx - half, back, far + side * wall, -0.5, height + 0.1)});
        b.add({box(cx + half, cx + half + wall, back, far + side * wall, -0.5, height + 0.1)});
        min_segment = half + 3.5;  // keep the next room from overlapping this one
      }
      x += door;
    }
  }
}

}  // namespace form::sim
