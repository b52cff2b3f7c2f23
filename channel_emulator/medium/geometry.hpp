// Plane geometry for line-of-sight tests. Units: m.
#pragma once

#include <vector>

#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

using agent::Vec2;

// Whether segments ab and cd share a point (touching and collinear overlap count).
bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);
// Ray casting; points on the boundary may go either way.
bool point_in_polygon(Vec2 p, const std::vector<Vec2>& polygon);
// Whether the segment ab crosses or lies inside the polygon.
bool segment_crosses_polygon(Vec2 a, Vec2 b, const std::vector<Vec2>& polygon);

}  // namespace tacc::channel
