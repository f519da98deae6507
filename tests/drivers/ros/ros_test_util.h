#pragma once

// Helpers of the ROS end-to-end tests: child processes in their own process groups, roscore on
// a free loopback port, waiting with a timeout.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace pickplace::drivers::ros1::testing {

/// How many times slower than a release build the nodes of this build run: under
/// ThreadSanitizer the motion planners get this many times their time limits (`live
/// --time-scale`) and the tests wait as many times longer for planning.
#if defined(__SANITIZE_THREAD__)
inline constexpr int kSlowdown = 50;
#else
inline constexpr int kSlowdown = 1;
#endif

/// The folder of this test process (ROS_HOME, logs, one sub-folder per test), with roscore and
/// the test's ROS node running (ros_test_main.cc): ROS_MASTER_URI points at that roscore.
std::filesystem::path RosTestDir();

inline int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

/// A child in its own process group (roscore starts rosmaster and rosout under it), its output
/// in `log`. It gets SIGINT when this process dies (a sanitizer stopping the test, a crash), so
/// no node or roscore outlives the test.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGINT);
    if (getppid() != parent) _exit(127);  // the test died before prctl
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

/// Exit status after SIGINT, or -1 when it did not exit within the timeout (then its process
/// group is killed).
inline int InterruptAndWait(pid_t pid, double timeout_s) {
  kill(pid, SIGINT);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(-pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

/// On scope exit, stops a child unless it was reaped already (InterruptAndWait): the children
/// of a test that stopped at a failed ASSERT. SIGINT first, so that the node flushes its log
/// (its output to a file is block-buffered, and a SIGKILL loses it); then its process group is
/// killed.
class ChildGuard {
 public:
  explicit ChildGuard(pid_t* pid) : pid_(pid) {}
  ChildGuard(const ChildGuard&) = delete;
  ChildGuard& operator=(const ChildGuard&) = delete;
  ~ChildGuard() {
    if (*pid_ <= 0 || waitpid(*pid_, nullptr, WNOHANG) != 0) return;
    InterruptAndWait(*pid_, 30.0);
    kill(-*pid_, SIGKILL);
  }

 private:
  pid_t* pid_;
};

/// The first line of a sanitizer's report in a log (ThreadSanitizer, AddressSanitizer,
/// LeakSanitizer, UndefinedBehaviorSanitizer), or "" when there is none: a child's report fails
/// the test even when the child exited 0.
inline std::string SanitizerReport(const std::string& log) {
  for (const char* mark : {"WARNING: ThreadSanitizer", "ERROR: ThreadSanitizer",
                           "ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:"}) {
    const std::size_t at = log.find(mark);
    if (at == std::string::npos) continue;
    const std::size_t begin = log.rfind('\n', at);
    const std::size_t from = begin == std::string::npos ? 0 : begin + 1;
    return log.substr(from, log.find('\n', at) - from);
  }
  return "";
}

/// True when no process of the group is left.
inline bool GroupGone(pid_t pgid) { return kill(-pgid, 0) != 0 && errno == ESRCH; }

inline std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Polls `pred` every 50 ms until it holds or `timeout_s` passed; its last value.
template <class Pred>
bool WaitFor(Pred pred, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}

}  // namespace pickplace::drivers::ros1::testing
