// Frenet frame of a reference line and full-state Frenet <-> Cartesian conversion.
#pragma once

namespace lgl::planning {

/// A state in the Frenet frame, with time derivatives (not s-derivatives).
struct FrenetState {
  double s = 0.0;     ///< arc length along the reference line [m]
  double s_d = 0.0;   ///< ds/dt [m/s]
  double s_dd = 0.0;  ///< d2s/dt2 [m/s^2]
  double l = 0.0;     ///< signed lateral offset, + to the right (HighwayEnv +y) [m]
  double l_d = 0.0;   ///< dl/dt [m/s]
  double l_dd = 0.0;  ///< d2l/dt2 [m/s^2]
};

/// A point-mass state in the world frame (HighwayEnv frame: x along the road, +y towards higher lane
/// ids; heading 0 drives to +x, positive heading turns towards +y).
struct CartesianState {
  double x = 0.0;             ///< position [m]
  double y = 0.0;             ///< position [m]
  double heading = 0.0;       ///< direction of the velocity [rad]
  double speed = 0.0;         ///< |velocity| [m/s], >= 0
  double acceleration = 0.0;  ///< tangential acceleration dv/dt [m/s^2]
  double curvature = 0.0;     ///< path curvature d(heading)/d(arc length) [1/m], + turns to +y
};

/// A reference line for the Frenet frame. Only a straight line exists today; a curved line (with
/// kappa_r, dkappa_r in the Werling relations) can implement the same interface later.
class ReferenceLine {
 public:
  virtual ~ReferenceLine() = default;
  /// Frenet state of a Cartesian state. Exact (no projection error) for the straight line.
  [[nodiscard]] virtual FrenetState to_frenet(const CartesianState& c) const = 0;
  /// Cartesian state of a Frenet state. If the speed is ~0 the heading is that of the line.
  [[nodiscard]] virtual CartesianState to_cartesian(const FrenetState& f) const = 0;
  /// Position only: (s, l) -> (x, y), cheaper than a full state conversion.
  virtual void to_xy(double s, double l, double& x, double& y) const = 0;
};

/// Straight reference line along +x through (x0, y_ref): s = x - x0, l = y - y_ref.
/// For a HighwayEnv road use `highway_reference_line(lane_width)`, which puts the line on the left
/// edge of lane 0 (y_ref = -lane_width/2), so lane k's centre is l = (k + 0.5) lane_width and its
/// world y is k * lane_width.
class StraightReferenceLine final : public ReferenceLine {
 public:
  explicit StraightReferenceLine(double y_ref = 0.0, double x0 = 0.0) : x0_(x0), y_ref_(y_ref) {}
  [[nodiscard]] FrenetState to_frenet(const CartesianState& c) const override;
  [[nodiscard]] CartesianState to_cartesian(const FrenetState& f) const override;
  void to_xy(double s, double l, double& x, double& y) const override {
    x = s + x0_;
    y = l + y_ref_;
  }
  [[nodiscard]] double y_ref() const { return y_ref_; }
  [[nodiscard]] double x0() const { return x0_; }

 private:
  double x0_;     // x at s = 0 [m]
  double y_ref_;  // y at l = 0 [m]
};

/// A straight multi-lane road (HighwayEnv "highway-v0" layout): lane 0 leftmost.
struct RoadGeometry {
  int lanes_count = 4;      ///< number of lanes
  double lane_width = 4.0;  ///< lane width [m]

  /// Frenet l of lane `lane`'s centre: (lane + 0.5) * lane_width.
  [[nodiscard]] double lane_center_l(int lane) const { return (lane + 0.5) * lane_width; }
  /// Lane whose band (k w, (k+1) w] holds l (a boundary goes to the lower index, as sim::Road::lane_at),
  /// clamped to [0, lanes_count - 1].
  [[nodiscard]] int lane_of_l(double l) const;
  /// Width of the whole road [m] (l from 0 to this).
  [[nodiscard]] double width() const { return lanes_count * lane_width; }
};

/// The reference line that gives the RoadGeometry convention in the HighwayEnv world frame.
[[nodiscard]] inline StraightReferenceLine highway_reference_line(double lane_width) {
  return StraightReferenceLine(-0.5 * lane_width, 0.0);
}

}  // namespace lgl::planning
