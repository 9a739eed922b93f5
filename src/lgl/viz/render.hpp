// Draws a Scene into an RGB image with cairo and writes PNG files.
#pragma once

#include <string>

#include "lgl/viz/scene.hpp"

namespace lgl::viz {

/// World (x, y) of the image's top-left corner for this scene and camera.
[[nodiscard]] Point camera_origin(const Scene& scene, const Camera& camera);

/// Pixel (column, row) of a world point: floor((world - origin) * px_per_m), as HighwayEnv.
[[nodiscard]] Point world_to_pixel(const Point& world, const Point& origin, const Camera& camera);

/// Renders: road and lane markings, areas, trajectory, cars (ego last), labels, text.
/// Throws std::invalid_argument for a non-positive image size or scale.
[[nodiscard]] Image render(const Scene& scene, const Camera& camera = {});

/// `image` encoded as a PNG file's bytes. `what` names it in errors (std::invalid_argument for an image whose size
/// does not match its data, std::runtime_error if cairo fails).
[[nodiscard]] std::string encode_png(const Image& image, const std::string& what = "image");

/// Writes `image` as PNG to `path`, whole or not at all (lgl::write_file_atomically).
/// Throws lgl::InputError naming the path if it is a directory or its folder is missing, std::runtime_error
/// if the write fails.
void write_png(const Image& image, const std::string& path);

/// Reads a PNG file (any cairo-readable format) into an RGB image (alpha dropped).
/// Throws std::runtime_error naming the path if it cannot be read.
[[nodiscard]] Image read_png(const std::string& path);

}  // namespace lgl::viz
