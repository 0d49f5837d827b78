#include "jawsim/render/video.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <system_error>
#include <vector>

extern char** environ;

namespace jawsim::render {

std::string frame_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, kFramePattern, k);
  return name;
}

bool ffmpeg_available() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      return true;
    }
  }
  return false;
}

namespace {

bool fail(std::string* message, const std::string& why) {
  if (message != nullptr) *message = "video: " + why;
  return false;
}

std::vector<std::string> ffmpeg_arguments(const std::filesystem::path& frames_dir, double fps,
                                          const std::filesystem::path& out_mp4) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  return {"ffmpeg",
          "-nostdin",
          "-hide_banner",
          "-loglevel",
          "error",
          "-y",
          "-framerate",
          rate,
          "-i",
          (frames_dir / kFramePattern).string(),
          "-vf",
          "pad=ceil(iw/2)*2:ceil(ih/2)*2",
          "-c:v",
          "libx264",
          "-pix_fmt",
          "yuv420p",
          "-movflags",
          "+faststart",
          out_mp4.string()};
}

// The last non-empty line of ffmpeg's stderr: its error, in one line.
std::string last_line(const std::string& text) {
  std::stringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Runs argv (PATH lookup) with stdin and stdout on /dev/null, stderr captured into
// `err`. Returns the exit status, or -1 (errno-style reason in err) when it cannot start
// or dies of a signal.
int run(const std::vector<std::string>& args, std::string& err) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) {
    err = std::strerror(errno);
    return -1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], 2);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[1]);
  if (rc != 0) {
    ::close(pipe_fd[0]);
    err = std::strerror(rc);
    return -1;
  }
  char buf[4096];
  for (ssize_t got; (got = ::read(pipe_fd[0], buf, sizeof buf)) != 0;) {
    if (got > 0)
      err.append(buf, static_cast<std::size_t>(got));
    else if (errno != EINTR)
      break;
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  err += "killed by signal " + std::to_string(WTERMSIG(status));
  return -1;
}

}  // namespace

bool encode_video(const std::filesystem::path& frames_dir, double fps,
                  const std::filesystem::path& out_mp4, std::string* message) {
  if (message != nullptr) message->clear();
  if (!ffmpeg_available()) {
    return fail(message, "ffmpeg not found on the PATH, no " + out_mp4.filename().string() +
                             " written (install it, e.g. apt-get install ffmpeg)");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(frames_dir / frame_name(0), ec)) {
    return fail(message, "no frames to encode: '" + (frames_dir / frame_name(0)).string() +
                             "' does not exist");
  }
  if (!(fps > 0.0)) return fail(message, "frame rate must be > 0");
  std::string err;
  const int status = run(ffmpeg_arguments(frames_dir, fps, out_mp4), err);
  if (status != 0) {
    const std::string why = last_line(err);
    return fail(message, "ffmpeg failed writing '" + out_mp4.string() + "'" +
                             (why.empty() ? std::string() : ": " + why));
  }
  return true;
}

}  // namespace jawsim::render
