#ifndef COOPNAV__TESTS__SUPPORT__CHILD_PROCESS_HPP_
#define COOPNAV__TESTS__SUPPORT__CHILD_PROCESS_HPP_

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace coopnav::testing
{

/// A process started by a test: output captured to a file, bounded in time, and always
/// cleaned up by PID (SIGTERM, then SIGKILL) when the object goes away.
class ChildProcess
{
public:
  ChildProcess(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// Exit code once the process ended within `timeout`, else nullopt (still running).
  /// A process killed by a signal reports 128 + signal.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// SIGTERM, then SIGKILL after `grace`; returns the exit code.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  bool running();
  /// Everything the process wrote to stdout and stderr so far.
  std::string output() const;

private:
  pid_t pid_{-1};
  std::optional<int> exit_code_;
  std::string log_path_;
};

/// A DDS domain id for this test process, so parallel ctest runs do not hear each other.
int unique_domain_id();

}  // namespace coopnav::testing

#endif  // COOPNAV__TESTS__SUPPORT__CHILD_PROCESS_HPP_
