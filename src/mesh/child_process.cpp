#include "child_process.hpp"

#include "jawsim/base/huge_page_heap.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define JAWSIM_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JAWSIM_ASAN 1
#endif
#endif

namespace jawsim::detail {

namespace {

using Clock = std::chrono::steady_clock;

// The child's exit status when operator new fails (the limit was reached).
constexpr int kExitOutOfMemory = 101;
// ... when serve() threw, and when the answer could not be written.
constexpr int kExitThrew = 102;
constexpr int kExitCannotAnswer = 103;

#ifdef JAWSIM_ASAN
constexpr bool kLimitAddressSpace = false;  // ASan's shadow alone exceeds any such limit
#else
constexpr bool kLimitAddressSpace = true;
#endif

// A request on the wire: this header, then `size` bytes. An answer: a u64 size, then the
// bytes. Both ends are this build (native byte order).
struct RequestHeader {
  double time_s;
  std::uint64_t memory_bytes;
  std::uint64_t size;
};

// Bytes of address space this process holds now (the first field of /proc/self/statm,
// in pages): a request's memory limit is counted on top of it.
std::size_t address_space_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  unsigned long pages = 0;
  const int read = std::fscanf(f, "%lu", &pages);
  std::fclose(f);
  return read == 1 ? pages * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

// CPU seconds this process has used, rounded up.
rlim_t cpu_used_s() {
  rusage self{};
  ::getrusage(RUSAGE_SELF, &self);
  const double s = static_cast<double>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) +
                   1e-6 * static_cast<double>(self.ru_utime.tv_usec + self.ru_stime.tv_usec);
  return static_cast<rlim_t>(std::ceil(s));
}

// Sets the soft limit (best effort: the parent's watchdog still holds), never above the
// hard one, which stays as inherited so a later request may raise the soft limit again.
void set_soft_limit(int resource, rlim_t value) {
  rlimit limit{};
  if (::getrlimit(resource, &limit) != 0) return;
  limit.rlim_cur = limit.rlim_max == RLIM_INFINITY ? value : std::min(value, limit.rlim_max);
  ::setrlimit(resource, &limit);
}

// This request's limits: CPU time counted from what the child has used so far, address
// space from what it holds now (its heap kept from earlier requests included), so every
// request gets the whole allowance.
void limit_request(const RequestHeader& header) {
  const double time_s = std::min(header.time_s, 1e9);
  set_soft_limit(RLIMIT_CPU, cpu_used_s() + static_cast<rlim_t>(std::ceil(time_s)) + 1);
  if (kLimitAddressSpace) {
    set_soft_limit(RLIMIT_AS, header.memory_bytes > 0 ? address_space_bytes() + header.memory_bytes
                                                      : RLIM_INFINITY);
  }
}

void out_of_memory() {
  ::_exit(kExitOutOfMemory);
}

// The child's own output (assimp's assertion text, a sanitizer report) would break the
// one-line error: its exit status is what the parent reports.
void silence_output() {
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null < 0) return;
  ::dup2(null, STDOUT_FILENO);
  ::dup2(null, STDERR_FILENO);
  ::close(null);
}

// Reads exactly `size` bytes (blocking); false at end of file or on an error.
bool read_all(int fd, char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// The child: answers requests until the parent closes its end (or dies), then leaves
// with _exit (no atexit handlers, no destructors, no flushing of the parent's buffers).
[[noreturn]] void serve_forever(int fd, ChildServe serve) {
  silence_output();
  {
    const rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);  // a crash of the importer writes no core file
  }
  std::set_new_handler(out_of_memory);
  // A read touches tens of megabytes (assimp's OBJ reader alone clears a 16 MB buffer):
  // about 9000 faults of 4 KB, most of the child's CPU time, without huge pages.
  put_heap_on_huge_pages();
  std::string request, reply;
  for (;;) {
    RequestHeader header{};
    if (!read_all(fd, reinterpret_cast<char*>(&header), sizeof header)) ::_exit(0);
    request.resize(header.size);
    if (!read_all(fd, request.data(), request.size())) ::_exit(0);
    limit_request(header);
    reply.clear();
    int status = 0;
    try {
      status = serve(request, reply);
    } catch (...) {
      status = kExitThrew;
    }
    if (status != 0) ::_exit(status);
    const std::uint64_t size = reply.size();
    if (!send_all(fd, reinterpret_cast<const char*>(&size), sizeof size) ||
        !send_all(fd, reply.data(), reply.size()))
      ::_exit(kExitCannotAnswer);
  }
}

enum class Read { kDone, kEndOfFile, kTimedOut };

// Appends `size` bytes from `fd` to `bytes` (in chunks, never sized by `size` up front:
// a damaged child might claim anything) before `deadline`.
Read read_until(int fd, std::size_t size, Clock::time_point deadline, std::string& bytes) {
  char buffer[65536];
  while (size > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return Read::kTimedOut;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
    if (ready <= 0) continue;  // interrupted or timed out: the deadline check decides
    const ssize_t n = ::read(fd, buffer, std::min(size, sizeof buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Read::kEndOfFile;  // the child is gone (its status tells why)
    bytes.append(buffer, static_cast<std::size_t>(n));
    size -= static_cast<std::size_t>(n);
  }
  return Read::kDone;
}

int reap(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

bool send_all(int fd, const char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    // MSG_NOSIGNAL: a peer that is gone is an error here, not a SIGPIPE for the run.
    const ssize_t n = ::send(fd, data + done, size - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool ServingChild::start(ChildOutcome& outcome) {
  int fds[2];
  // CLOEXEC: a program jawsim spawns (ffmpeg, python) never holds the importer's socket.
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    outcome.code = errno;
    return false;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    outcome.code = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    serve_forever(fds[1], serve_);
  }
  ::close(fds[1]);
  pid_ = pid;
  owner_ = ::getpid();
  fd_ = fds[0];
  answered_ = 0;
  return true;
}

void ServingChild::stop() {
  if (pid_ <= 0) return;
  ::close(fd_);
  // Only the process that started the child ends it: a forked copy of this object (a
  // process forked by other code that then calls exit) just drops its copy of the socket.
  if (owner_ == ::getpid()) {
    ::kill(pid_, SIGKILL);
    reap(pid_);
  }
  pid_ = -1;
  fd_ = -1;
  answered_ = 0;
}

// The child ended during a request: why.
ChildOutcome ServingChild::ended(ChildOutcome outcome, bool timed_out) {
  if (timed_out) ::kill(pid_, SIGKILL);
  ::close(fd_);
  const int status = reap(pid_);
  pid_ = -1;
  fd_ = -1;
  answered_ = 0;
  outcome.bytes.clear();
  if (timed_out || (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU)) {
    outcome.end = ChildOutcome::End::kTimedOut;
  } else if (WIFSIGNALED(status)) {
    outcome.end = ChildOutcome::End::kSignalled;
    outcome.code = WTERMSIG(status);
  } else if (WEXITSTATUS(status) == kExitOutOfMemory) {
    outcome.end = ChildOutcome::End::kOutOfMemory;
  } else {
    outcome.end = ChildOutcome::End::kExited;
    outcome.code = WEXITSTATUS(status);
  }
  return outcome;
}

ChildOutcome ServingChild::call(const std::string& request, const ChildLimits& limits) {
  ChildOutcome outcome;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(limits.time_s));
  if (pid_ <= 0 && !start(outcome)) return outcome;  // kNotStarted, errno
  const RequestHeader header{limits.time_s, limits.memory_bytes, request.size()};
  if (!send_all(fd_, reinterpret_cast<const char*>(&header), sizeof header) ||
      !send_all(fd_, request.data(), request.size()))
    return ended(std::move(outcome), false);  // the child is gone
  std::string size_bytes;
  Read r = read_until(fd_, sizeof(std::uint64_t), deadline, size_bytes);
  if (r == Read::kDone) {
    std::uint64_t size = 0;
    std::memcpy(&size, size_bytes.data(), sizeof size);
    // No answer is larger than the memory the child may hold: a larger claim is damage.
    if (limits.memory_bytes > 0 && size > limits.memory_bytes) {
      stop();
      outcome.end = ChildOutcome::End::kExited;  // exited, with no answer: malformed
      return outcome;
    }
    r = read_until(fd_, size, deadline, outcome.bytes);
  }
  if (r != Read::kDone) return ended(std::move(outcome), r == Read::kTimedOut);
  outcome.end = ChildOutcome::End::kExited;
  outcome.code = 0;
  ++answered_;
  return outcome;
}

}  // namespace jawsim::detail
