#pragma once
// Running the real rimud binary from a test: its exit status, stdout and stderr.

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rimu::test {

// A child process left running (the daemon, a paced replay), killed if still alive at
// destruction.
class RunningProcess {
 public:
  // closed_pipe: stderr is a pipe whose reading end is closed before the child runs (a log
  // reader that has gone); err() is then empty.
  enum class Stderr { file, closed_pipe };
  explicit RunningProcess(const std::vector<std::string>& argv, Stderr stderr_to = Stderr::file);
  ~RunningProcess();
  RunningProcess(const RunningProcess&) = delete;
  RunningProcess& operator=(const RunningProcess&) = delete;

  int pid() const { return pid_; }
  void signal(int sig) const;
  // Waits up to timeout_ms; the exit status, or -1 on timeout / abnormal end.
  int wait(int timeout_ms);
  // The signal that ended it, once wait() has seen it end; 0 if it exited.
  int end_signal() const { return end_signal_; }
  std::string out() const;
  std::string err() const;
  // Waits up to timeout for `text` in its stderr after the first `from` bytes (a log line is
  // the event a test waits on, never a fixed sleep).
  bool stderr_shows(const std::string& text, std::size_t from = 0,
                    std::chrono::milliseconds timeout = std::chrono::seconds(10)) const;

 private:
  int pid_ = -1;
  bool reaped_ = false;
  int end_signal_ = 0;
  std::string dir_;
};

// One line-protocol client of a Unix socket.
class LineClient {
 public:
  // Retries the connect until timeout_ms (the server may still be starting).
  LineClient(const std::string& path, int timeout_ms);
  ~LineClient();
  bool connected() const { return fd_ >= 0; }
  void send(const std::string& text);
  // The next line without its newline; empty on timeout or EOF.
  std::string read_line(int timeout_ms);

 private:
  int fd_ = -1;
  std::string buffer_;
};

// Polls predicate until it holds (true) or timeout passes (false): for an event another
// process or thread makes happen, with a deadline generous enough for a loaded machine.
bool wait_until(const std::function<bool()>& predicate, std::chrono::milliseconds timeout = std::chrono::seconds(10));

struct ProcessResult {
  int exit_status = -1;  // -1: did not exit normally
  std::string out;
  std::string err;
};

// Runs argv[0] with the arguments, waits, collects both streams (through files, so a large
// output cannot dead-lock a pipe).
ProcessResult run_process(const std::vector<std::string>& argv);

// The JSON object of each line; a line that is not a JSON object fails the calling test
// with its number.
std::vector<nlohmann::json> parse_json_lines(const std::string& text);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);
// A fresh directory under the test's temporary directory.
std::string make_temp_dir(const std::string& stem);

}  // namespace rimu::test
