// Oriented-box geometry for collision checks (separating-axis test); pure functions.
#pragma once

namespace lgl::planning {

/// A rectangle of a car: centre, heading of its long axis, full length and width.
struct OrientedBox {
  double cx = 0.0;       ///< centre x [m]
  double cy = 0.0;       ///< centre y [m]
  double heading = 0.0;  ///< direction of the length axis [rad]
  double length = 5.0;   ///< full extent along the heading [m]
  double width = 2.0;    ///< full extent across the heading [m]
};

/// True if the two boxes overlap or touch (a gap of exactly 0 counts as contact, as in HighwayEnv).
/// Separating-axis test over the 4 edge normals, preceded by a bounding-circle rejection.
[[nodiscard]] bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);

/// Same, with precomputed cos/sin of both headings (hot path: avoids repeated trig).
[[nodiscard]] bool boxes_overlap(const OrientedBox& a, double cos_a, double sin_a,
                                 const OrientedBox& b, double cos_b, double sin_b);

}  // namespace lgl::planning
