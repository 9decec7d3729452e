#pragma once
// Real child processes for integration tests: spawn with output to a log, poll, kill, wait.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace gs::testing {

inline std::filesystem::path binDir() {
  if (const char* d = std::getenv("GS_BIN_DIR"); d && *d) return d;
  return std::filesystem::read_symlink("/proc/self/exe").parent_path();
}

inline std::filesystem::path sourceDir() {
  if (const char* d = std::getenv("GS_SOURCE_DIR"); d && *d) return d;
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
}

inline std::filesystem::path tempDir(const std::string& name) {
  auto d =
      std::filesystem::temp_directory_path() / ("gs_it_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Process {
 public:
  Process() = default;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() { kill(SIGKILL); }

  bool start(const std::vector<std::string>& args, const std::filesystem::path& log) {
    log_ = log;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    running_ = rc == 0;
    return running_;
  }

  bool running() {
    if (!running_) return false;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      running_ = false;
      status_ = st;
    }
    return running_;
  }

  // Exit code, or -signal, or INT_MIN on timeout (the process is then killed).
  int wait(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(SIGKILL);
        return INT32_MIN;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (WIFEXITED(status_)) return WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) return -WTERMSIG(status_);
    return INT32_MIN;
  }

  void kill(int sig) {
    if (running()) {
      ::kill(pid_, sig);
      if (sig == SIGKILL) {
        waitpid(pid_, &status_, 0);
        running_ = false;
      }
    }
  }

  std::string log() const { return readFile(log_); }

 private:
  pid_t pid_ = -1;
  bool running_ = false;
  int status_ = 0;
  std::filesystem::path log_;
};

// A DDS domain id and partition private to this test process.
inline uint32_t testDomain(uint32_t salt = 0) {
  return 1 + (static_cast<uint32_t>(::getpid()) * 7 + salt) % 230;
}

}  // namespace gs::testing
