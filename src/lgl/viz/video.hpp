// Animated GIF / MP4 writer that pipes raw RGB frames into the `ffmpeg` command.
#pragma once

#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "lgl/util/files.hpp"

#include "lgl/viz/scene.hpp"

namespace lgl::viz {

/// True if an `ffmpeg` executable is on PATH.
[[nodiscard]] bool ffmpeg_available();

enum class VideoFormat {
  kGif,  ///< palettegen/paletteuse two-pass palette, loops forever
  kMp4,  ///< H.264 (libx264), yuv420p, even-padded size
};

/// Thrown by VideoWriter::finish() when its `cancelled` callback asked to stop: ffmpeg was killed and the partial
/// file removed.
struct EncodingCancelled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Streams frames to ffmpeg, which writes `path + ".part"` (an AtomicFile); close() (or finish() and commit())
/// renames it to `path` on success. A writer destroyed before that removes the partial output.
class VideoWriter {
 public:
  /// Starts ffmpeg. Throws std::runtime_error if ffmpeg is missing ("ffmpeg not found on PATH ..."),
  /// std::invalid_argument for a bad size or fps and lgl::InputError if `path` is a directory, its
  /// folder does not exist or no file can be created there.
  VideoWriter(std::string path, int width, int height, double fps, VideoFormat format);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends a frame; throws std::invalid_argument if its size differs, lgl::IoError naming the path if ffmpeg
  /// stopped accepting data (it died: a full disk, a signal).
  void add(const Image& frame);
  /// Finishes the file: finish(), then commit().
  void close();
  /// Waits for ffmpeg to complete the file, still under its temporary name. Throws lgl::IoError naming the path
  /// if ffmpeg failed (a full disk, a signal), std::runtime_error if no frame was added; either way the partial
  /// file is removed. With `cancelled`, polled every few ms while ffmpeg encodes: once it returns true, ffmpeg is
  /// killed and EncodingCancelled thrown (e.g. a Ctrl-C: encoding a GIF can take seconds); if it throws, ffmpeg
  /// is killed too and the exception passes on.
  void finish(const std::function<bool()>& cancelled = {});
  /// Renames the finished file into place (AtomicFile::commit), e.g. once a caller's other outputs are written.
  void commit();
  [[nodiscard]] int frames() const { return frames_; }

 private:
  std::string path_;
  std::unique_ptr<AtomicFile> file_;  // ffmpeg writes its write_path(); close() commits it
  int width_;
  int height_;
  int frames_ = 0;
  /// Closes ffmpeg's input, killing it first if asked.
  void close_input(bool kill_it);
  /// close_input(), then waits for ffmpeg; returns its waitpid status (-1: none).
  int end_encoder(bool kill_it);
  std::FILE* pipe_ = nullptr;  // ffmpeg's standard input
  int pid_ = -1;               // ffmpeg's shell (the leader of its own process group)
};

/// Format from the file extension (.gif or .mp4); throws std::invalid_argument otherwise.
[[nodiscard]] VideoFormat video_format_for(const std::string& path);

}  // namespace lgl::viz
