#pragma once
/// \file video.hpp
/// Frame file names and the H.264 video made from them with ffmpeg, when it is there.

#include <filesystem>
#include <string>

namespace jawsim::render {

/// printf pattern of the frame files, as ffmpeg's image2 reader takes it.
inline constexpr const char* kFramePattern = "frame_%05d.png";

/// Name of the k-th rendered frame: frame_name(0) == "frame_00000.png". Number the
/// frames a run writes consecutively from 0 (ffmpeg stops at the first gap).
std::string frame_name(int k);

/// True when an executable `ffmpeg` is on the PATH (nothing is run).
bool ffmpeg_available();

/// Encodes frames_dir/frame_%05d.png (from frame 0) at `fps` into out_mp4 with
///   ffmpeg -nostdin -hide_banner -loglevel error -y -framerate FPS -i DIR/frame_%05d.png
///          -vf pad=ceil(iw/2)*2:ceil(ih/2)*2 -c:v libx264 -pix_fmt yuv420p
///          -movflags +faststart OUT
/// (yuv420p so common players open it; it needs even sizes, hence the pad). ffmpeg is
/// started with posix_spawnp and an argument vector, so paths need no quoting; its
/// stderr is captured. Returns false, never throws or crashes, when ffmpeg is missing,
/// there is no frame_00000.png, or ffmpeg fails; `message` (if given) then says why in
/// one line (ffmpeg's last error line included). On success message is left empty.
bool encode_video(const std::filesystem::path& frames_dir, double fps,
                  const std::filesystem::path& out_mp4, std::string* message = nullptr);

}  // namespace jawsim::render
