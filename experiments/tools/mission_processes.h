#pragma once
// `mission run`'s child processes (one gsd, N uav-sim): started with their output in a log of
// their own, polled, stopped.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace gs::experiments {

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  std::filesystem::path log;
};

// The line of a child's log that says why it failed: the last error line, else the last line.
std::string failureLine(const std::filesystem::path& log);

// Starts `args` with stdout and stderr appended to `log`.
bool spawnChild(Child& child, const std::vector<std::string>& args,
                const std::filesystem::path& log);

// Whether the child still runs; once it has ended, its wait status is in `status`.
bool poll(Child& c);
std::string describeExit(const Child& c);

// SIGTERM to every running child, SIGKILL to those still running after `grace`.
void stopAll(std::vector<Child>& children, std::chrono::seconds grace);

std::string randomHex(int n);

// The REST token for gsd in a file only its owner can read (created 0600, whatever the
// umask), so that it is not on gsd's command line for every `ps` to show.
bool writeTokenFile(const std::filesystem::path& path, const std::string& token);

// gsd prints "gsd: listening on http://HOST:PORT/" once it serves; -1 if it did not within
// `timeout` or ended first.
int waitForPort(const std::filesystem::path& log, const Child& gsd, std::chrono::seconds timeout);

std::filesystem::path selfDir();  // the folder of this executable (gsd, uav-sim beside it)

}  // namespace gs::experiments
