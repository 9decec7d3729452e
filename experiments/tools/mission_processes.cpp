#include "mission_processes.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <thread>

extern char** environ;

namespace gs::experiments {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string failureLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("error") != std::string::npos || line.find("critical") != std::string::npos) {
      last_error = line;
    }
  }
  return last_error.empty() ? last : last_error;
}

bool spawnChild(Child& child, const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int rc = posix_spawn(&child.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  child.running = rc == 0;
  child.log = log;
  if (rc != 0) std::cerr << "mission: cannot start " << args[0] << ": " << strerror(rc) << "\n";
  return rc == 0;
}

bool poll(Child& c) {
  if (!c.running) return false;
  int status = 0;
  if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
    c.running = false;
    c.status = status;
    return false;
  }
  return true;
}

std::string describeExit(const Child& c) {
  if (WIFEXITED(c.status)) return "exit code " + std::to_string(WEXITSTATUS(c.status));
  if (WIFSIGNALED(c.status)) return "killed by signal " + std::to_string(WTERMSIG(c.status));
  return "ended";
}

void stopAll(std::vector<Child>& children, std::chrono::seconds grace) {
  for (auto& c : children) {
    if (poll(c)) kill(c.pid, SIGTERM);
  }
  const auto deadline = Clock::now() + grace;
  for (;;) {
    bool any = false;
    for (auto& c : children) any = poll(c) || any;
    if (!any) return;
    if (Clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& c : children) {
    if (poll(c)) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
  }
}

std::string randomHex(int n) {
  std::random_device rd;
  std::string s;
  for (int i = 0; i < n; ++i) s += "0123456789abcdef"[rd() % 16];
  return s;
}

bool writeTokenFile(const fs::path& path, const std::string& token) {
  std::error_code ec;
  fs::remove(path, ec);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  const std::string line = token + "\n";
  const bool ok = ::fchmod(fd, 0600) == 0 &&
                  ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  return ok;
}

int waitForPort(const fs::path& log, const Child& gsd, std::chrono::seconds timeout) {
  const std::regex re("listening on http://[^:]+:([0-9]+)/");
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline && gsd.running) {
    std::ifstream in(log);
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (std::regex_search(line, m, re)) return std::stoi(m[1]);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

fs::path selfDir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}

}  // namespace gs::experiments
