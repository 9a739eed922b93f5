#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "../common/files.hpp"
#include "lgl/util/error.hpp"
#include "lgl/viz/render.hpp"
#include "lgl/viz/video.hpp"

using namespace lgl::viz;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) { return lgl::test::fresh_dir("lgl_viz_test_", name); }

Scene sample_scene(double ego_x) {
  Scene s;
  CarShape ego;
  ego.x = ego_x;
  ego.y = 4.0;
  ego.color = colors::kEgo;
  ego.ego = true;
  ego.label = "ego";
  s.cars.push_back(CarShape{ego_x + 30.0, 8.0, 0.0, 5.0, 2.0, colors::kCar, false, "v1"});
  s.cars.push_back(ego);
  for (int i = 0; i <= 40; ++i) s.trajectory.push_back(Point{ego_x + i * 1.5, 4.0 + 4.0 * i / 40.0});
  s.areas.push_back(AreaOverlay{{{ego_x + 40, 6}, {ego_x + 60, 6}, {ego_x + 60, 10}, {ego_x + 40, 10}},
                                Color{255, 200, 0, 80}, Color{255, 200, 0, 220}, "area"});
  s.text = "t = 1.0 s\nv = 25.0 m/s";
  return s;
}

bool same(const std::uint8_t* p, const Color& c) { return p[0] == c.r && p[1] == c.g && p[2] == c.b; }

std::string head_bytes(const fs::path& p, std::size_t n) {
  std::ifstream f(p, std::ios::binary);
  std::string b(n, '\0');
  f.read(b.data(), static_cast<std::streamsize>(n));
  return b;
}

}  // namespace

TEST(Viz, PngHasExpectedSizeAndEgoColourAtEgoPixel) {
  const fs::path dir = temp_dir("png");
  const Camera cam;  // 1000 x 160 at 5.5 px/m, ego at 30 % of the width
  const Scene scene = sample_scene(123.0);
  const fs::path file = dir / "frame.png";
  write_png(render(scene, cam), file.string());
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  EXPECT_EQ(head_bytes(file, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image img = read_png(file.string());
  ASSERT_EQ(img.width, 1000);
  ASSERT_EQ(img.height, 160);
  // Hand-computed: column 0.3 * 1000 = 300; the road's middle (y = 6) is the image's middle row
  // (80), so y = 4 is 2 m * 5.5 px/m = 11 rows above: row 69.
  EXPECT_TRUE(same(img.at(300, 69), colors::kEgo));
  // The other car: 30 m ahead (165 px) and 2 m below the middle (11 px).
  EXPECT_TRUE(same(img.at(465, 91), colors::kCar));
  // Far from any car the road is grey, and there is no ego colour.
  EXPECT_TRUE(same(img.at(900, 150), colors::kRoad));
  // Ego colour appears only around the ego (a 5 m x 2 m box is 27.5 x 11 px).
  int ego_px = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (same(img.at(x, y), colors::kEgo)) {
        ++ego_px;
        EXPECT_LT(std::abs(x - 300), 16);
        EXPECT_LT(std::abs(y - 69), 8);
      }
  EXPECT_GT(ego_px, 150);
  // The trajectory is drawn in its colour somewhere ahead of the ego.
  bool red = false;
  for (int x = 320; x < 600 && !red; ++x)
    for (int y = 0; y < img.height && !red; ++y) red = same(img.at(x, y), colors::kTrajectory);
  EXPECT_TRUE(red);
  fs::remove_all(dir);
}

TEST(Viz, CameraFollowsTheEgo) {
  const Camera cam;
  for (double x : {0.0, 500.0, 9000.0}) {
    const Image img = render(sample_scene(x), cam);
    EXPECT_TRUE(same(img.at(300, 69), colors::kEgo)) << "ego at x = " << x;
  }
  Camera follow = cam;
  follow.follow_y = true;
  const Image img = render(sample_scene(10.0), follow);
  EXPECT_TRUE(same(img.at(300, 80), colors::kEgo));
}

TEST(Viz, WritePngFailsClearly) {
  const Image img = render(sample_scene(0.0));
  try {
    write_png(img, "/nonexistent-dir/x.png");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.png"), std::string::npos);
  }
  EXPECT_THROW(render(sample_scene(0.0), Camera{0, 10}), std::invalid_argument);
}

TEST(Viz, GifWriterProducesAnimatedGif) {
  if (!ffmpeg_available()) GTEST_SKIP() << "ffmpeg not on PATH";
  const fs::path dir = temp_dir("gif");
  const fs::path file = dir / "run.gif";
  Camera cam;
  cam.width = 300;
  cam.height = 80;
  {
    VideoWriter w(file.string(), cam.width, cam.height, 15.0, video_format_for(file.string()));
    for (int k = 0; k < 10; ++k) w.add(render(sample_scene(2.0 * k), cam));
    EXPECT_FALSE(fs::exists(file));  // only the .part exists until close()
    w.close();
    EXPECT_EQ(w.frames(), 10);
  }
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  EXPECT_EQ(head_bytes(file, 6), "GIF89a");
  EXPECT_GT(fs::file_size(file), 500u);
  fs::remove_all(dir);
}

// A read-only old GIF is replaced like any output, with its mode: ffmpeg opens the temporary by name and got
// EACCES when the temporary had the old file's 0444 from its creation ("lgl run --out" failed). Modes bind no
// root, so as root the writer runs in a child that has become nobody.
TEST(Viz, AReadOnlyOldGifIsReplacedWithItsMode) {
  if (!ffmpeg_available()) GTEST_SKIP() << "ffmpeg not on PATH";
  const fs::path dir = temp_dir("read_only_gif");
  const uid_t nobody = 65534;
  if (::geteuid() == 0 && ::chown(dir.c_str(), nobody, nobody) != 0) GTEST_SKIP() << "cannot give the folder to nobody";
  const fs::path file = dir / "demo.gif";
  const std::string failed = lgl::test::in_unprivileged_child([&]() -> std::string {
    { std::ofstream(file) << "old"; }
    if (::chmod(file.c_str(), 0444) != 0) return "chmod";
    Camera cam;
    cam.width = 120;
    cam.height = 40;
    VideoWriter w(file.string(), cam.width, cam.height, 15.0, VideoFormat::kGif);  // threw "ffmpeg stopped accepting frames"
    for (int k = 0; k < 3; ++k) w.add(render(sample_scene(2.0 * k), cam));
    w.close();
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0 || (st.st_mode & 07777) != 0444) return "the committed file's mode";
    return head_bytes(file, 6) == "GIF89a" ? "" : "the committed file is no GIF";
  });
  EXPECT_EQ(failed, "");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  fs::remove_all(dir);
}

TEST(Viz, Mp4WriterProducesMp4) {
  if (!ffmpeg_available()) GTEST_SKIP() << "ffmpeg not on PATH";
  const fs::path dir = temp_dir("mp4");
  const fs::path file = dir / "run.mp4";
  Camera cam;
  cam.width = 301;  // odd: the writer pads to even for yuv420p
  cam.height = 81;
  VideoWriter w(file.string(), cam.width, cam.height, 15.0, VideoFormat::kMp4);
  for (int k = 0; k < 10; ++k) w.add(render(sample_scene(2.0 * k), cam));
  w.close();
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(head_bytes(file, 8).substr(4, 4), "ftyp");
  fs::remove_all(dir);
}

TEST(Viz, VideoWriterRejectsBadInput) {
  EXPECT_THROW((void)video_format_for("x.avi"), std::invalid_argument);
  if (!ffmpeg_available()) GTEST_SKIP() << "ffmpeg not on PATH";
  const fs::path dir = temp_dir("bad");
  const fs::path file = dir / "bad.gif";
  {
    VideoWriter w(file.string(), 300, 80, 15.0, VideoFormat::kGif);
    Camera cam;
    cam.width = 200;
    cam.height = 80;
    EXPECT_THROW(w.add(render(sample_scene(0.0), cam)), std::invalid_argument);
    EXPECT_THROW(w.close(), std::runtime_error);  // no frames: nothing written
  }
  EXPECT_FALSE(fs::exists(file));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);  // no temporary left
  fs::remove_all(dir);
}

// ffmpeg failing to write the file (a full disk; here a stand-in first on PATH) is an lgl::IoError naming the
// output, the machine's failure (the CLI's "lgl: error: ...", exit 1), not an internal error; no file is left.
TEST(Viz, AFailedFfmpegIsAnIoErrorNamingTheFile) {
  const fs::path dir = temp_dir("ffmpeg_fails");
  fs::create_directories(dir / "bin");
  std::ofstream(dir / "bin" / "ffmpeg") << "#!/bin/sh\ncat > /dev/null\nexit 1\n";
  fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
  const lgl::test::PathPrefix on_path(dir / "bin");  // restored whatever the test throws
  const fs::path file = dir / "out.gif";
  try {
    VideoWriter w(file.string(), 300, 80, 15.0, VideoFormat::kGif);
    Camera cam;
    cam.width = 300;
    cam.height = 80;
    w.add(render(sample_scene(0.0), cam));
    w.finish();
    ADD_FAILURE() << "a failed ffmpeg passed";
  } catch (const lgl::IoError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ": cannot write: ffmpeg failed (exit status 1)");
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // bin only: no temporary
  fs::remove_all(dir);
}

// Review 23: a terminal's Ctrl-C reached ffmpeg too, which printed "Error writing trailer ..." beside lgl's own
// "interrupted; nothing written". ffmpeg now runs in a process group of its own, and a writer abandoned without
// close() (an interrupted run) kills it instead of waiting for it. Here a stand-in ffmpeg reports its pid and
// process group and would sleep for a minute.
TEST(Viz, FfmpegRunsInItsOwnProcessGroupAndAnAbandonedWriterStopsIt) {
  const fs::path dir = temp_dir("ffmpeg_group");
  fs::create_directories(dir / "bin");
  const fs::path info = dir / "info";
  std::ofstream(dir / "bin" / "ffmpeg") << "#!/bin/sh\necho \"$$ $(cut -d' ' -f5 /proc/$$/stat)\" > " << info.string()
                                        << ".tmp\nmv " << info.string() << ".tmp " << info.string() << "\nexec sleep 60\n";
  fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
  const lgl::test::PathPrefix on_path(dir / "bin");
  const fs::path file = dir / "out.gif";
  const auto start = std::chrono::steady_clock::now();
  long pid = 0, group = 0;
  {
    VideoWriter w(file.string(), 300, 80, 15.0, VideoFormat::kGif);
    while (!fs::exists(info) && std::chrono::steady_clock::now() - start < std::chrono::seconds(20)) usleep(10000);
    ASSERT_TRUE(fs::exists(info));
    std::ifstream(info) >> pid >> group;
  }  // destroyed without close()
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(pid, 0);
  EXPECT_EQ(group, pid);  // the leader of its own group
  EXPECT_NE(group, static_cast<long>(getpgrp()));
  EXPECT_LT(seconds, 30.0);  // not the stand-in's minute
  EXPECT_EQ(kill(static_cast<pid_t>(pid), 0), -1);
  EXPECT_EQ(errno, ESRCH);
  EXPECT_FALSE(fs::exists(file));
  fs::remove_all(dir);
}

// Review 33 (D4): finish() with a `cancelled` callback stops waiting once it says so: ffmpeg (here a stand-in that
// reads its input and then "encodes" for a minute) is killed, EncodingCancelled thrown and nothing left behind;
// a callback that never fires leaves the real ffmpeg's file complete.
TEST(Viz, ACancelledFinishKillsFfmpegAndLeavesNoFile) {
  Camera cam;
  cam.width = 300;
  cam.height = 80;
  const fs::path dir = temp_dir("ffmpeg_cancel");
  if (ffmpeg_available()) {
    const fs::path file = dir / "whole.gif";
    VideoWriter w(file.string(), cam.width, cam.height, 15.0, VideoFormat::kGif);
    for (int k = 0; k < 3; ++k) w.add(render(sample_scene(2.0 * k), cam));
    int polls = 0;
    w.finish([&] { return ++polls < 0; });
    w.commit();
    EXPECT_EQ(head_bytes(file, 6), "GIF89a");
    fs::remove(file);
  }
  fs::create_directories(dir / "bin");
  const fs::path info = dir / "pid";
  std::ofstream(dir / "bin" / "ffmpeg") << "#!/bin/sh\necho $$ > " << info.string() << ".tmp\nmv " << info.string()
                                        << ".tmp " << info.string() << "\ncat > /dev/null\nexec sleep 60\n";
  fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
  const lgl::test::PathPrefix on_path(dir / "bin");
  const fs::path file = dir / "out.gif";
  // A callback that says stop, and one that throws (review 36: ffmpeg was then left running, and a zombie): either
  // way ffmpeg is killed and reaped and no file is left.
  for (const bool throws : {false, true}) {
    const auto start = std::chrono::steady_clock::now();
    int polls = 0;
    fs::remove(info);
    {
      VideoWriter w(file.string(), cam.width, cam.height, 15.0, VideoFormat::kGif);
      // one frame (72 KB) is more than the pipe holds, so once add() returns the stand-in has started and written
      // its pid file
      w.add(render(sample_scene(0.0), cam));
      if (throws) {
        EXPECT_THROW(w.finish([&]() -> bool { if (++polls >= 3) throw std::logic_error("callback"); return false; }),
                     std::logic_error);
      } else {
        EXPECT_THROW(w.finish([&] { return ++polls >= 3; }), EncodingCancelled);
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_GE(polls, 3) << throws;
    EXPECT_LT(seconds, 30.0) << throws;  // not the stand-in's minute (a bound for a hang, not a speed target)
    long pid = 0;
    std::ifstream(info) >> pid;
    ASSERT_GT(pid, 0) << throws;
    EXPECT_EQ(kill(static_cast<pid_t>(pid), 0), -1) << throws;  // killed and reaped
    EXPECT_EQ(errno, ESRCH) << throws;
    EXPECT_FALSE(fs::exists(file)) << throws;
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2) << throws;  // bin, pid
  }
  fs::remove_all(dir);
}

// Review 33 (T3): when lgl dies without a word (SIGKILL, or _exit here), ffmpeg is not left running: it sees the end
// of its input and ends. A child process makes the writer and dies; the stand-in ffmpeg reads its input to the end
// and then says so.
TEST(Viz, FfmpegEndsWhenLglDies) {
  const fs::path dir = temp_dir("ffmpeg_orphan");
  fs::create_directories(dir / "bin");
  const fs::path ended = dir / "ended";
  // (its output not on the test's, and its wait bounded: a regression must fail the test, not hang the run)
  std::ofstream(dir / "bin" / "ffmpeg") << "#!/bin/sh\nexec > /dev/null 2>&1\ntimeout 30 cat > /dev/null\necho $$ > "
                                        << ended.string() << ".tmp\nmv " << ended.string() << ".tmp " << ended.string()
                                        << "\n";
  fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
  const lgl::test::PathPrefix on_path(dir / "bin");
  const pid_t child = fork();
  ASSERT_NE(child, -1);
  if (child == 0) {
    VideoWriter* w = new VideoWriter((dir / "out.gif").string(), 300, 80, 15.0, VideoFormat::kGif);
    (void)w;
    _exit(0);  // as if killed: no destructor, no close()
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(ended) && std::chrono::steady_clock::now() - start < std::chrono::seconds(20)) usleep(10000);
  EXPECT_TRUE(fs::exists(ended)) << "ffmpeg did not see the end of its input";
  fs::remove_all(dir);
}
