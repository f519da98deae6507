// live_bench: `pickplace live` against `pickplace sim-node` with the PR2's sensor rates (narrow
// stereo at 10 Hz, a tilting-laser sweep each second, 100 scan lines per sweep), the live node
// pinned to one core with taskset. Prints the median latency from a cloud's arrival to the
// updated collision map (target <= 50 ms) and whether the node keeps up (no cloud dropped
// because the previous one was still being processed).
//
//   ./build/bench/live_bench [--duration S] [--live-cpu N] [--sim-cpu N]
//
// Starts its own roscore on a free loopback port (ROS_HOME and logs in a temporary folder) and
// stops everything it started with SIGINT.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

pid_t Spawn(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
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

int Stop(pid_t pid) {
  kill(pid, SIGINT);
  for (int i = 0; i < 400; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(-pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

double Field(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.e+]+)"))) return -1;
  return std::stod(m[1]);
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 30.0;
  int live_cpu = 0, sim_cpu = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--duration") duration_s = std::atof(argv[i + 1]);
    if (a == "--live-cpu") live_cpu = std::atoi(argv[i + 1]);
    if (a == "--sim-cpu") sim_cpu = std::atoi(argv[i + 1]);
  }
  const fs::path dir =
      fs::temp_directory_path() / ("pickplace_live_bench_" + std::to_string(getpid()));
  fs::create_directories(dir / "ros");
  const int port = FreeLoopbackPort();
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", master.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  setenv("ROS_HOSTNAME", "127.0.0.1", 1);
  setenv("ROS_HOME", (dir / "ros").c_str(), 1);
  setenv("ROS_LOG_DIR", (dir / "ros" / "log").c_str(), 1);

  std::printf("live_bench: roscore on %s, live on cpu %d, sim-node on cpu %d, %.0f s\n",
              master.c_str(), live_cpu, sim_cpu, duration_s);
  const pid_t core = Spawn({PICKPLACE_ROSCORE, "-p", std::to_string(port)}, dir / "roscore.log");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const pid_t sim = Spawn({"taskset", "-c", std::to_string(sim_cpu), PICKPLACE_BIN, "sim-node",
                           "--stereo-rate", "10", "--quiet"},
                          dir / "sim.log");
  const pid_t live = Spawn({"taskset", "-c", std::to_string(live_cpu), PICKPLACE_BIN, "live",
                            "--quiet", "--stats", (dir / "stats.json").string()},
                           dir / "live.log");
  std::this_thread::sleep_for(std::chrono::duration<double>(duration_s));
  const int live_rc = Stop(live);
  const int sim_rc = Stop(sim);
  Stop(core);

  std::ifstream in(dir / "stats.json");
  const std::string stats((std::istreambuf_iterator<char>(in)), {});
  if (live_rc != 0 || stats.empty()) {
    std::fprintf(stderr, "live_bench: live exited with %d (sim-node %d); see %s\n", live_rc, sim_rc,
                 dir.c_str());
    return 1;
  }
  const double received = Field(stats, "stereo_received");
  const double updates = Field(stats, "updates");
  const double dropped = Field(stats, "stereo_dropped");
  const double median = Field(stats, "median_latency_ms");
  std::printf(
      "stereo clouds received %.0f, updates %.0f, dropped while busy %.0f (%.1f %%), "
      "laser sweeps %.0f\n",
      received, updates, dropped, received > 0 ? 100.0 * dropped / received : 0.0,
      Field(stats, "sweeps"));
  std::printf(
      "latency arrival -> collision map: median %.1f ms, p90 %.1f ms (target <= 50 ms: %s)\n",
      median, Field(stats, "p90_latency_ms"), median <= 50.0 ? "met" : "MISSED");
  std::printf(
      "latency cloud stamp -> collision map: median %.1f ms; Perception::Update median "
      "%.1f ms\n",
      Field(stats, "median_age_ms"), Field(stats, "median_update_ms"));
  std::printf(
      "the rest (medians): queue %.1f ms, PointCloud2 conversion %.1f ms, tf %.1f ms, collision "
      "map publishing %.1f ms; after it, markers and world JSON %.1f ms\n",
      Field(stats, "median_queue_ms"), Field(stats, "median_convert_ms"),
      Field(stats, "median_tf_ms"), Field(stats, "median_publish_ms"),
      Field(stats, "median_after_ms"));
  std::printf("keeps up on one core: %s\n", dropped == 0 && updates > 0 ? "yes" : "NO");
  fs::remove_all(dir);
  return 0;
}
