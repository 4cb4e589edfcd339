#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace coopnav::testing
{

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env)
{
  char tmpl[] = "/tmp/coopnav-test-child-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) {
    throw std::runtime_error("cannot create a log file for the child process");
  }
  log_path_ = tmpl;
  pid_ = fork();
  if (pid_ < 0) {
    close(fd);
    throw std::runtime_error("fork failed");
  }
  if (pid_ == 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    dup2(devnull, STDIN_FILENO);
    for (const auto& [k, v] : env) {
      setenv(k.c_str(), v.c_str(), 1);
    }
    std::vector<char*> args;
    for (const auto& a : argv) {
      args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fd);
}

ChildProcess::~ChildProcess()
{
  if (pid_ > 0 && !exit_code_) {
    stop();
  }
  if (!log_path_.empty()) {
    unlink(log_path_.c_str());
  }
}

std::optional<int> ChildProcess::wait_for(std::chrono::milliseconds timeout)
{
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!exit_code_) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_code_;
}

bool ChildProcess::running() { return !wait_for(std::chrono::milliseconds(0)).has_value(); }

int ChildProcess::stop(std::chrono::milliseconds grace)
{
  if (exit_code_) {
    return *exit_code_;
  }
  kill(pid_, SIGTERM);
  if (auto code = wait_for(grace)) {
    return *code;
  }
  kill(pid_, SIGKILL);
  return wait_for(std::chrono::milliseconds(5000)).value_or(-1);
}

std::string ChildProcess::output() const
{
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int unique_domain_id()
{
  // Tests run side by side (ctest -j) and each may start a fleet of processes, so a domain
  // derived from the PID alone collides now and then. Each test process claims a domain with
  // an exclusive lock on a file, held until it exits (the kernel drops it even after a
  // crash). tests/process/proc_util.py claims from the same pool.
  //
  // The pool's domains are 4 apart: the RTPS port of participant index p in domain d is
  // 7400 + 250 d + 10 + 2 p, and unicast discovery probes every index up to the shipped
  // 400, i.e. 800 ports into the next three domains. Two tests one domain apart heard each
  // other's samples in CI (both vendors, a reader got 4000 of 2000).
  static const int claimed = [] {
    constexpr int kFirst = 100;
    constexpr int kStride = 4;
    constexpr int kCount = 33;  // 100..228: the highest whose probed ports stay below 65536
    for (int k = 0; k < kCount; ++k) {
      const int id = kFirst + kStride * static_cast<int>((getpid() + k) % kCount);
      const std::string path = "/tmp/coopnav-test-domain-" + std::to_string(id) + ".lock";
      const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        return id;  // fd stays open: the lock lives as long as this process
      }
      if (fd >= 0) {
        ::close(fd);
      }
    }
    return kFirst + kStride * static_cast<int>(getpid() % kCount);
  }();
  return claimed;
}

}  // namespace coopnav::testing
