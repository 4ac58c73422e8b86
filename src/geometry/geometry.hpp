// Planar geometry shared by every module: vectors, poses, angle wrapping, the rectangle footprint and
// the point/segment/box distances that collision checking and ray casting are built from.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ddpnav {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  constexpr Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  constexpr bool operator==(const Vec2&) const = default;
  constexpr double dot(Vec2 o) const { return x * o.x + y * o.y; }
  constexpr double cross(Vec2 o) const { return x * o.y - y * o.x; }
  constexpr double squared_norm() const { return x * x + y * y; }
  // sqrt, not std::hypot: robot-scale values cannot overflow, and hypot's guards cost ~20 ns a
  // call (7 % of a DDP cycle, perf).
  double norm() const { return std::sqrt(x * x + y * y); }
};

inline constexpr Vec2 operator*(double s, Vec2 v) { return v * s; }
inline double distance(Vec2 a, Vec2 b) { return (a - b).norm(); }

/// Wraps an angle to [-pi, pi).
inline double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  // Angles already in range skip the library call: fmod(b, 2 pi) is exact, so it is b itself for
  // b in [0, 2 pi) (-0 included) and the result is the same bits (the heading critics call this
  // once per sample, and fmod was 0.6 % of BM_MppiNav2Size).
  const double b = a + std::numbers::pi;
  if (b >= 0.0 && b < two_pi) return b - std::numbers::pi;
  a = std::fmod(b, two_pi);
  if (a < 0.0) a += two_pi;
  return a - std::numbers::pi;
}

/// A rigid transform in the plane: position and heading (yaw, rad).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Vec2 position() const { return {x, y}; }
  /// Maps a point given in this pose's frame into the parent frame.
  Vec2 transform(Vec2 local) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * local.x - s * local.y, y + s * local.x + c * local.y};
  }
  /// Maps a point given in the parent frame into this pose's frame.
  Vec2 inverse_transform(Vec2 world) const { return inverse_transform(world, std::cos(yaw), std::sin(yaw)); }
  /// inverse_transform with cos(yaw) and sin(yaw) given: for many points in one pose's frame, the
  /// same arithmetic with the two calls made once.
  Vec2 inverse_transform(Vec2 world, double c, double s) const {
    const double dx = world.x - x, dy = world.y - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  /// Composition: `child` expressed in this pose's frame, returned in the parent frame.
  Pose2 compose(const Pose2& child) const {
    const Vec2 p = transform(child.position());
    return {p.x, p.y, wrap_angle(yaw + child.yaw)};
  }
};

struct Circle {
  Vec2 center;
  double radius = 0.0;
};

/// An axis-aligned (in its own frame) rectangle centred on the body origin.
struct RectangleFootprint {
  double length = 0.0;  // along the body x axis (m)
  double width = 0.0;   // along the body y axis (m)

  double half_length() const { return 0.5 * length; }
  double half_width() const { return 0.5 * width; }
  double circumscribed_radius() const { return std::hypot(half_length(), half_width()); }
  double inscribed_radius() const { return std::min(half_length(), half_width()); }
};

/// Distance from a point given in the rectangle's own frame to the rectangle (0 inside).
inline double distance_to_rectangle_local(Vec2 p_local, const RectangleFootprint& rect) {
  const double dx = std::max(std::abs(p_local.x) - rect.half_length(), 0.0);
  const double dy = std::max(std::abs(p_local.y) - rect.half_width(), 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

/// Distance from a world point to a rectangle placed at `pose` (0 inside).
inline double distance_to_rectangle(Vec2 p, const Pose2& pose, const RectangleFootprint& rect) {
  return distance_to_rectangle_local(pose.inverse_transform(p), rect);
}

/// Closest point to `p` on the segment a-b.
inline Vec2 closest_point_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + ab * t;
}

inline double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) { return distance(p, closest_point_on_segment(p, a, b)); }

/// True when a rectangle at `pose` overlaps (or touches) the circle.
inline bool rectangle_intersects_circle(const Pose2& pose, const RectangleFootprint& rect, const Circle& c) {
  return distance_to_rectangle(c.center, pose, rect) <= c.radius;
}

}  // namespace ddpnav
