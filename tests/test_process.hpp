#pragma once
// Running the dustdem binary from a test: to completion (exit code and output), or in the
// background as a real second process (its pid, to signal it, and its output file).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "test_paths.hpp"

struct ProcessResult {
  int rc;
  std::string output;
};

inline ProcessResult run_shell(const std::string& cmd_line) {
  const std::string cmd = cmd_line + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int status = pclose(pipe.release());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline ProcessResult run_dustdem(const std::string& args) { return run_shell(dustdem_binary() + " " + args); }

// Single quotes for sh (paths with spaces or newlines).
inline std::string sh_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// dustdem ARGS in the background, stdout and stderr into output_file; exec'd, so the pid is
// dustdem's own.
class Background {
 public:
  Background(const std::string& args, const std::string& output_file) {
    const std::string cmd = "exec " + dustdem_binary() + " " + args + " > " + sh_quoted(output_file) + " 2>&1";
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() {
    if (pid_ > 0 && !done_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  // SIGTERM, then the exit code (-1: killed by a signal).
  int stop() {
    kill(pid_, SIGTERM);
    return wait();
  }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    done_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
};

// Polls until pred() holds (true) or the timeout passes (false).
template <class Pred>
bool wait_until(Pred pred, double seconds = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}
