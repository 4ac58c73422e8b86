// Projection of points onto a polyline of evenly spaced points: the DDP system's path distance
// at its checkpoints (DdpSystemPlanner::measure_paths, once per sample and checkpoint; 22 % of
// BM_DdpSystemCycleBySpeed/20 when done one point at a time, docs/PERFORMANCE.md).
#pragma once

#include <cstddef>

#include "geometry/geometry.hpp"

namespace ddpnav {

struct PathProjection {
  double distance = 0.0;  // m from the point to the polyline path[0, n)
  double arc = 0.0;       // arc coordinate of the projection, `spacing` m per point
};

/// The first of path[0, n) nearest to p (least squared distance; NaN never wins), refined on the
/// segments to its two neighbours so that the arc is not quantised to the spacing. n = 0 gives
/// distance sqrt(max double) and arc 0.
PathProjection project_on_points(const Vec2* path, std::size_t n, double spacing, Vec2 p);

/// project_on_points for four points at once, one per AVX2 double lane, each lane doing that
/// function's operations in its order (the bits are equal; test PathProjection.*). Portable
/// builds (-DDDPNAV_PORTABLE) call project_on_points four times.
void project_on_points4(const Vec2* path, std::size_t n, double spacing, const Vec2 p[4], PathProjection out[4]);

/// Whether project_on_points4 runs in vector lanes in this build.
bool has_vector_path_projection();

}  // namespace ddpnav
