#include "form_sim/scene.hpp"

#include <algorithm>
#include <cmath>

#include "form/error.hpp"

namespace form::sim {

Scene::Scene(GroundGrid ground, std::vector<Primitive> solids) : ground_(std::move(ground)) {
  const GroundGrid& g = ground_;
  if (g.nx <= 0 || g.ny <= 0 || g.cell <= 0.0 ||
      g.heights.size() != static_cast<size_t>(g.nx + 1) * static_cast<size_t>(g.ny + 1)) {
    throw form::Error("sim::Scene: ground grid has inconsistent size");
  }
  const size_t cells = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny);
  cell_top_.assign(cells, -1e30f);
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const size_t v = static_cast<size_t>(iy) * (g.nx + 1) + ix;
      const double top = std::max({g.heights[v], g.heights[v + 1], g.heights[v + g.nx + 1], g.heights[v + g.nx + 2]});
      cell_top_[static_cast<size_t>(iy) * g.nx + ix] = static_cast<float>(top);
    }
  }
  // Cell ranges covered by each solid's bounds; solids outside the grid are dropped.
  struct Range {
    int x0, x1, y0, y1;
  };
  std::vector<Range> ranges;
  for (const Primitive& p : solids) {
    const Bounds b = bounds(p);
    const int x0 = static_cast<int>(std::floor((b.lo.x() - g.origin.x()) / g.cell));
    const int x1 = static_cast<int>(std::floor((b.hi.x() - g.origin.x()) / g.cell));
    const int y0 = static_cast<int>(std::floor((b.lo.y() - g.origin.y()) / g.cell));
    const int y1 = static_cast<int>(std::floor((b.hi.y() - g.origin.y()) / g.cell));
    if (x1 < 0 || y1 < 0 || x0 >= g.nx || y0 >= g.ny) continue;
    solids_.push_back(p);
    solid_z_.emplace_back(static_cast<float>(b.lo.z()) - 1e-3f, static_cast<float>(b.hi.z()) + 1e-3f);
    ranges.push_back({std::max(x0, 0), std::min(x1, g.nx - 1), std::max(y0, 0), std::min(y1, g.ny - 1)});
  }
  std::vector<std::uint32_t> count(cells + 1, 0);
  for (const Range& r : ranges)
    for (int iy = r.y0; iy <= r.y1; ++iy)
      for (int ix = r.x0; ix <= r.x1; ++ix) ++count[static_cast<size_t>(iy) * g.nx + ix + 1];
  for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_items_.resize(cell_start_.back());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < ranges.size(); ++i) {
    const Range& r = ranges[i];
    const float top = static_cast<float>(bounds(solids_[i]).hi.z());
    for (int iy = r.y0; iy <= r.y1; ++iy) {
      for (int ix = r.x0; ix <= r.x1; ++ix) {
        const size_t c = static_cast<size_t>(iy) * g.nx + ix;
        cell_items_[fill[c]++] = static_cast<std::uint32_t>(i);
        cell_top_[c] = std::max(cell_top_[c], top);
      }
    }
  }
  top_ = *std::max_element(cell_top_.begin(), cell_top_.end());
}

int Scene::cell_of(double x, double y) const {
  const int ix = std::clamp(static_cast<int>(std::floor((x - ground_.origin.x()) / ground_.cell)), 0, ground_.nx - 1);
  const int iy = std::clamp(static_cast<int>(std::floor((y - ground_.origin.y()) / ground_.cell)), 0, ground_.ny - 1);
  return iy * ground_.nx + ix;
}

// The two triangles of cell (ix, iy). Each is a plane z = h00 + a u + b v over the cell's
// local coordinates (u, v) in [0, 1]^2, so the hit is one division plus an inside test.
double Scene::ground_hit(int ix, int iy, const Ray& ray, double tmin, double tmax) const {
  const GroundGrid& g = ground_;
  const size_t v = static_cast<size_t>(iy) * (g.nx + 1) + ix;
  const double h00 = g.heights[v], h10 = g.heights[v + 1];
  const double h01 = g.heights[v + g.nx + 1], h11 = g.heights[v + g.nx + 2];
  const double inv = 1.0 / g.cell;
  const double u0 = (ray.origin.x() - g.origin.x()) * inv - ix, v0 = (ray.origin.y() - g.origin.y()) * inv - iy;
  const double du = ray.dir.x() * inv, dv = ray.dir.y() * inv;
  constexpr double eps = 1e-9;
  double best = kNoHit;
  for (int tri = 0; tri < 2; ++tri) {
    // Upper-right triangle (u >= v): a = h10 - h00, b = h11 - h10; the other: a = h11 - h01, b = h01 - h00.
    const double a = tri == 0 ? h10 - h00 : h11 - h01;
    const double b = tri == 0 ? h11 - h10 : h01 - h00;
    const double denom = ray.dir.z() - a * du - b * dv;
    if (std::abs(denom) < 1e-15) continue;
    const double t = (h00 + a * u0 + b * v0 - ray.origin.z()) / denom;
    if (t < tmin || t > tmax || t >= best) continue;
    const double u = u0 + t * du, w = v0 + t * dv;
    if (u < -eps || u > 1.0 + eps || w < -eps || w > 1.0 + eps) continue;
    if (tri == 0 ? u + eps < w : w + eps < u) continue;
    best = t;
  }
  return best;
}

double Scene::raycast(const Ray& ray, double tmin, double tmax) const {
  const GroundGrid& g = ground_;
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.dir;
  double t_end = tmax;
  if (d.z() > 1e-12) t_end = std::min(t_end, (top_ - o.z()) / d.z());  // nothing above top_
  // Clip to the grid's xy extent.
  double t_start = tmin;
  const double lo[2] = {g.origin.x(), g.origin.y()};
  const double hi[2] = {g.origin.x() + g.nx * g.cell, g.origin.y() + g.ny * g.cell};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < lo[i] || o[i] > hi[i]) return kNoHit;
      continue;
    }
    double t1 = (lo[i] - o[i]) / d[i], t2 = (hi[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_start = std::max(t_start, t1);
    t_end = std::min(t_end, t2);
  }
  if (t_start > t_end) return kNoHit;

  const double px = o.x() + t_start * d.x() - g.origin.x(), py = o.y() + t_start * d.y() - g.origin.y();
  int ix = std::clamp(static_cast<int>(std::floor(px / g.cell)), 0, g.nx - 1);
  int iy = std::clamp(static_cast<int>(std::floor(py / g.cell)), 0, g.ny - 1);
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  const double delta_x = std::abs(d.x()) < 1e-15 ? kNoHit : g.cell / std::abs(d.x());
  const double delta_y = std::abs(d.y()) < 1e-15 ? kNoHit : g.cell / std::abs(d.y());
  const auto next_boundary = [&](int i, int step, double origin, double oc, double dc) {
    if (std::abs(dc) < 1e-15) return kNoHit;
    const double edge = origin + (i + (step > 0 ? 1 : 0)) * g.cell;
    return (edge - oc) / dc;
  };
  double next_x = next_boundary(ix, step_x, g.origin.x(), o.x(), d.x());
  double next_y = next_boundary(iy, step_y, g.origin.y(), o.y(), d.y());

  double best = tmax;
  bool hit = false;
  double t_enter = t_start;
  while (true) {
    const double t_exit = std::min({next_x, next_y, t_end});
    const int c = iy * g.nx + ix;
    const double z_in = o.z() + d.z() * t_enter, z_out = o.z() + d.z() * t_exit;
    const float z_low = static_cast<float>(std::min(z_in, z_out)), z_high = static_cast<float>(std::max(z_in, z_out));
    if (z_low <= cell_top_[static_cast<size_t>(c)]) {
      const double tg = ground_hit(ix, iy, ray, tmin, best);
      if (tg < best) best = tg, hit = true;
      for (std::uint32_t k = cell_start_[static_cast<size_t>(c)]; k < cell_start_[static_cast<size_t>(c) + 1]; ++k) {
        // A solid the ray passes above or below within this cell is hit, if at all, in another
        // cell it also overlaps, and tested there.
        const Eigen::Vector2f& zr = solid_z_[cell_items_[k]];
        if (z_high < zr.x() || z_low > zr.y()) continue;
        const double t = intersect(solids_[cell_items_[k]], ray, tmin, best);
        if (t < best) best = t, hit = true;
      }
      if (hit && best <= t_exit) return best;
    }
    if (t_exit >= t_end) break;
    if (next_x < next_y) {
      ix += step_x;
      t_enter = next_x;
      next_x += delta_x;
      if (ix < 0 || ix >= g.nx) break;
    } else {
      iy += step_y;
      t_enter = next_y;
      next_y += delta_y;
      if (iy < 0 || iy >= g.ny) break;
    }
  }
  return hit ? best : kNoHit;
}

double Scene::ground_height(double x, double y) const {
  const GroundGrid& g = ground_;
  const int c = cell_of(x, y);
  const int ix = c % g.nx, iy = c / g.nx;
  const double u = std::clamp((x - g.origin.x()) / g.cell - ix, 0.0, 1.0);
  const double v = std::clamp((y - g.origin.y()) / g.cell - iy, 0.0, 1.0);
  const size_t k = static_cast<size_t>(iy) * (g.nx + 1) + ix;
  const double h00 = g.heights[k], h10 = g.heights[k + 1];
  const double h01 = g.heights[k + g.nx + 1], h11 = g.heights[k + g.nx + 2];
  return u >= v ? h00 + u * (h10 - h00) + v * (h11 - h10) : h00 + v * (h01 - h00) + u * (h11 - h01);
}

double Scene::surface_distance(const Eigen::Vector3d& x) const {
  double best = std::abs(x.z() - ground_height(x.x(), x.y()));
  const size_t c = static_cast<size_t>(cell_of(x.x(), x.y()));
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
    best = std::min(best, std::abs(signed_distance(solids_[cell_items_[k]], x)));
  return best;
}

bool Scene::is_free(const Eigen::Vector3d& x) const {
  if (x.z() <= ground_height(x.x(), x.y())) return false;
  const size_t c = static_cast<size_t>(cell_of(x.x(), x.y()));
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
    if (signed_distance(solids_[cell_items_[k]], x) <= 0.0) return false;
  return true;
}

}  // namespace form::sim
