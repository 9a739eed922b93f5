// Plain-data description of a highway scene to draw (no dependency on any other lgl layer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lgl::viz {

/// 8-bit RGBA colour.
struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

/// HighwayEnv's palette (highway_env.md §11).
namespace colors {
inline constexpr Color kRoad{100, 100, 100};
inline constexpr Color kLine{255, 255, 255};
inline constexpr Color kOutline{60, 60, 60};
inline constexpr Color kCar{100, 200, 255};       ///< IDM traffic (BLUE)
inline constexpr Color kEgo{50, 200, 0};          ///< ego (GREEN)
inline constexpr Color kCrashed{255, 100, 100};   ///< crashed car (RED)
inline constexpr Color kTrajectory{230, 30, 30};  ///< planned trajectory (paper's figure: red)
inline constexpr Color kText{255, 255, 255};
}  // namespace colors

/// A world-frame point (HighwayEnv frame: x along the road, +y towards higher lane ids).
struct Point {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< [m]
};

/// A car drawn as an oriented rectangle.
struct CarShape {
  double x = 0.0;        ///< centre x [m]
  double y = 0.0;        ///< centre y [m]
  double heading = 0.0;  ///< [rad]
  double length = 5.0;   ///< [m]
  double width = 2.0;    ///< [m]
  Color color = colors::kCar;  ///< fill colour
  bool ego = false;      ///< the camera follows the first ego car; drawn last, on top
  std::string label;     ///< optional text drawn next to the car
};

/// A filled polygon in the world frame (e.g. a guidance area), with an optional label.
struct AreaOverlay {
  std::vector<Point> polygon;            ///< vertices in order (closed implicitly)
  Color fill{255, 200, 0, 80};           ///< fill colour (alpha blends)
  Color outline{255, 200, 0, 220};       ///< outline colour
  std::string label;                     ///< drawn at the first vertex
};

/// Everything one frame shows.
struct Scene {
  int lanes_count = 4;                ///< lanes; lane k's centre is at y = first_lane_y + k * lane_width
  double lane_width = 4.0;            ///< [m]
  double first_lane_y = 0.0;          ///< world y of lane 0's centre [m] (HighwayEnv: 0)
  std::vector<CarShape> cars;         ///< all cars, ego included
  std::vector<Point> trajectory;      ///< planned trajectory polyline (may be empty)
  Color trajectory_color = colors::kTrajectory;
  std::vector<AreaOverlay> areas;     ///< overlays drawn under the cars
  std::string text;                   ///< overlay text, top-left; '\n' separates lines
};

/// Camera and image size. The camera follows the ego in x (ego at ego_screen_x * width, as in
/// HighwayEnv's 0.3); in y it centres the road unless follow_y, then the ego (HighwayEnv's 0.5).
struct Camera {
  int width = 1000;           ///< image width [px] (the authors' screen_width)
  int height = 160;           ///< image height [px]
  double px_per_m = 5.5;      ///< scale [px/m] (HighwayEnv's 5.5)
  double ego_screen_x = 0.3;  ///< ego's horizontal position as a fraction of the width
  bool follow_y = false;      ///< centre the ego vertically instead of the road
};

/// An RGB image, row-major, 3 bytes per pixel, no padding.
struct Image {
  int width = 0;                    ///< [px]
  int height = 0;                   ///< [px]
  std::vector<std::uint8_t> rgb;    ///< width * height * 3 bytes
  [[nodiscard]] const std::uint8_t* at(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  }
};

}  // namespace lgl::viz
