// The footprint boundary points that collision checks use, ordered by importance: the four
// corners first, then edge points filling the largest gaps first, so any prefix of the list covers
// the boundary as evenly as its size allows. DDP checks a shrinking prefix along the horizon.
#pragma once

#include <vector>

#include "geometry/geometry.hpp"

namespace ddpnav {

/// n >= 4 points on the rectangle boundary in the body frame, corners first.
std::vector<Vec2> ordered_footprint_points(const RectangleFootprint& footprint, int n);

/// For a prefix of k ordered points, the largest distance from any boundary point to its nearest
/// checked point: the margin a prefix check must add so that the whole boundary is covered.
double footprint_prefix_gap(const RectangleFootprint& footprint, const std::vector<Vec2>& ordered, int k);

}  // namespace ddpnav
