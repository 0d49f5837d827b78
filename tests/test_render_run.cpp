// `jawsim run` with rendering, as users see it: frames/frame_%05d.png numbered
// consecutively every k-th frame at the chosen size, initial_final.png twice as wide,
// pictures that are not blank, nothing drawn with --no-render or for an inline lattice,
// bad render keys refused in one line, and --video without ffmpeg a note, not a failure.
// Short runs at small sizes: a few seconds in all.

#include "jawsim/render/image.hpp"
#include "jawsim/render/png_io.hpp"

#include "cli_support.hpp"

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using jawsim::render::Image;
using nlohmann::json;

const fs::path kAssets = JAWSIM_SOURCE_ASSETS;

using jawsim::testing::load_json;
using jawsim::testing::Outcome;
using jawsim::testing::read_file;

// A bundled scene with its mesh paths made absolute, so it runs from anywhere.
json bundled_scene(const char* name) {
  json j = load_json(kAssets / "scenes" / name);
  if (j.contains("jaw")) {
    for (const char* key : {"skull", "mandible", "upper_teeth", "lower_teeth"})
      j["jaw"]["meshes"][key] = (kAssets / "meshes" / (std::string(key) + ".obj")).string();
  }
  if (j.contains("skin") && j["skin"].contains("face")) {
    j["skin"]["face"]["mesh"] = (kAssets / "meshes" / "face_coarse.glb").string();
    if (j["skin"]["face"].contains("eyes"))  // eat.json's, next to its head
      j["skin"]["face"]["eyes"] = (kAssets / "meshes" / "eyes.obj").string();
  }
  return j;
}

// Share of pixels that differ from the top-left one (the background) by more than a
// little: 0 for a blank picture.
double drawn_share(const Image& image) {
  const std::uint8_t* bg = image.pixel(0, 0);
  int drawn = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 12) ++drawn;
    }
  }
  return static_cast<double>(drawn) / (image.width * image.height);
}

int count_files(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

class RenderRun : public jawsim::testing::CliTest {
 protected:
  std::string run_args(const json& scene, const std::string& flags) {
    const fs::path p = dir_ / "scene.json";
    std::ofstream(p) << scene.dump(2);
    return "run '" + p.string() + "' --out '" + out().string() + "' " + flags;
  }

  fs::path out() const { return dir_ / "out"; }
};

TEST_F(RenderRun, FaceSceneWritesEveryKthFrameAndInitialFinal) {
  json j = bundled_scene("eat.json");
  j["output"] = {{"render_every", 2}, {"render_width", 64}, {"render_height", 48}};
  // 0.3 s at 30 fps: frames 0..9; every 2nd rendered gives 5 PNGs.
  const Outcome r = jawsim(run_args(j, "--duration 0.3 --render"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("; rendered 5 frames at 64x48, "), std::string::npos) << r.out;
  EXPECT_EQ(count_files(out() / "frames"), 5);
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", k);
    const Image frame = jawsim::render::read_png(out() / "frames" / name);
    EXPECT_EQ(frame.width, 64) << name;
    EXPECT_EQ(frame.height, 48) << name;
    EXPECT_GT(drawn_share(frame), 0.2) << name;  // the face fills much of the picture
  }
  const Image both = jawsim::render::read_png(out() / "initial_final.png");
  EXPECT_EQ(both.width, 128);
  EXPECT_EQ(both.height, 48);
  EXPECT_GT(drawn_share(both), 0.2);
  // The jaw has not started opening by 0.3 s (the motion starts then): the last frame.
  const json render = load_json(out() / "summary.json")["render"];
  EXPECT_EQ(render["frames"], 5);
  EXPECT_EQ(render["width"], 64);
  EXPECT_EQ(render["key_frame_s"], 9.0 / 30.0);
  EXPECT_GT(render["ms_per_frame"].get<double>(), 0.0);
}

TEST_F(RenderRun, NoRenderWritesNoPictures) {
  json j = bundled_scene("jaw_open_close.json");
  j["output"] = {{"render", true}, {"render_width", 32}, {"render_height", 24}};
  const Outcome r = jawsim(run_args(j, "--duration 0.05 --no-render"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out() / "summary.json"));
  EXPECT_FALSE(fs::exists(out() / "frames"));
  EXPECT_FALSE(fs::exists(out() / "initial_final.png"));
  EXPECT_FALSE(load_json(out() / "summary.json").contains("render"));
  EXPECT_EQ(r.out.find("rendered"), std::string::npos) << r.out;
}

TEST_F(RenderRun, RigOnlySceneDrawsBonesAndTeethAndKeysOnTheWidestOpening) {
  json j = bundled_scene("jaw_open_close.json");
  j["output"] = {{"render_every", 4}, {"render_width", 64}, {"render_height", 48}};
  // 0.5 s at 60 fps: frames 0..30, every 4th: 0, 4, ..., 28 gives 8 PNGs. The jaw opens
  // from 0.3 s on, so its widest opening within the run is the last frame, 0.5 s.
  const Outcome r = jawsim(run_args(j, "--duration 0.5 --render"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_files(out() / "frames"), 8);
  const Image first = jawsim::render::read_png(out() / "frames" / "frame_00000.png");
  EXPECT_GT(drawn_share(first), 0.2);
  const Image both = jawsim::render::read_png(out() / "initial_final.png");
  EXPECT_EQ(both.width, 128);
  // Mouth open: the right half differs from the left.
  int differing = 0;
  for (int y = 0; y < both.height; ++y)
    for (int x = 0; x < 64; ++x) differing += both.pixel(x, y)[0] != both.pixel(x + 64, y)[0];
  EXPECT_GT(differing, 64 * 48 / 50);
  EXPECT_EQ(load_json(out() / "summary.json")["render"]["key_frame_s"], 0.5);
}

TEST_F(RenderRun, KeyFrameTimeFromTheScene) {
  json j = bundled_scene("jaw_open_close.json");
  j["output"] = {
      {"render_every", 100}, {"render_width", 32}, {"render_height", 24}, {"key_frame_s", 0.1}};
  const Outcome r = jawsim(run_args(j, "--duration 0.2 --render"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_files(out() / "frames"), 1);  // only frame 0 is a 100th frame
  EXPECT_EQ(load_json(out() / "summary.json")["render"]["key_frame_s"], 6.0 / 60.0);
}

TEST_F(RenderRun, InlineLatticeHasNothingToDraw) {
  json j = load_json(kAssets / "scenes" / "two_node_chain.json");
  const Outcome r = jawsim(run_args(j, "--duration 0.1 --render"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("jawsim: render: nothing to draw (the scene has neither a face nor a "
                       "jaw), no frames written\n"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(out() / "frames"));
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(RenderRun, BadRenderKeysExit2WithOneLine) {
  json j = load_json(kAssets / "scenes" / "two_node_chain.json");
  j["output"]["render_view"] = "side";
  Outcome r = jawsim(run_args(j, ""));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "jawsim: " + (dir_ / "scene.json").string() +
                       ": output.render_view: unknown view 'side' (expected front, "
                       "three_quarter or profile)\n");
  j = load_json(kAssets / "scenes" / "two_node_chain.json");
  j["output"]["render_every"] = 0;
  r = jawsim(run_args(j, ""));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "jawsim: " + (dir_ / "scene.json").string() +
                       ": output.render_every: must be in [1, 100000], got 0\n");
  r = jawsim(
      run_args(load_json(kAssets / "scenes" / "two_node_chain.json"), "--render --no-render"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(RenderRun, VideoWithoutFfmpegIsANoteNotAFailure) {
  json j = bundled_scene("jaw_open_close.json");
  j["output"] = {{"render_width", 32}, {"render_height", 24}, {"render_every", 2}};
  const Outcome r = jawsim(run_args(j, "--duration 0.05 --video"), "PATH=/nonexistent");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("jawsim: video: ffmpeg is not on the PATH, so no animation.mp4; with "
                       "ffmpeg: ffmpeg -framerate 30 -i '" +
                       (out() / "frames").string() + "/frame_%05d.png'"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(count_files(out() / "frames"), 2);  // frames 0 and 2 of 0..3
  EXPECT_FALSE(fs::exists(out() / "animation.mp4"));
}

// A stand-in ffmpeg writes its last argument: the video lands in the output folder
// (through the staging folder) at the frame rate fps / render_every.
TEST_F(RenderRun, VideoWithFfmpegLandsInTheOutputFolder) {
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  std::ofstream(bin / "ffmpeg") << "#!/bin/sh\n"
                                << "echo \"$@\" > '" << (dir_ / "args.txt").string() << "'\n"
                                << "for last; do :; done; echo video > \"$last\"\n";
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  json j = bundled_scene("jaw_open_close.json");
  j["output"] = {{"render_width", 32}, {"render_height", 24}, {"render_every", 2}};
  const Outcome r =
      jawsim(run_args(j, "--duration 0.05 --video"), "PATH='" + bin.string() + ":/usr/bin:/bin'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(", animation.mp4 -> "), std::string::npos) << r.out;
  EXPECT_EQ(read_file(out() / "animation.mp4"), "video\n");
  EXPECT_NE(read_file(dir_ / "args.txt").find("-framerate 30 "), std::string::npos);
  EXPECT_TRUE(load_json(out() / "summary.json")["render"]["video"].get<bool>());
}

}  // namespace
