#pragma once
// The real rimud, live, on a FIFO bus: a scratch directory holding the FIFO of a
// `kind = "virtual"` source (no vcan or serial port on a build machine; the pipeline behind the
// source is the same), the health socket and the configuration naming both. What goes on the
// bus is the test's: a feeder it hands in, run on a thread, or writes of its own.

#include <sys/resource.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "rimud_process.hpp"

namespace rimu::test {

struct LiveRimudOptions {
  // Appended after the [socket] table's path line (so a bare key lands in [socket]); "@DIR@"
  // stands for the rig's directory.
  std::string extra_config;
  rlim_t file_size_limit_bytes = 0;                              // RLIMIT_FSIZE for rimud alone; 0: none
  std::vector<std::pair<std::string, std::string>> environment;  // set for rimud alone
  // rimud's stderr a pipe nobody reads any more (see RunningProcess::Stderr).
  RunningProcess::Stderr stderr_to = RunningProcess::Stderr::file;
};

class LiveRimud {
 public:
  // Writes the configuration and starts rimud on it; throws naming what failed.
  LiveRimud(const std::string& stem, LiveRimudOptions options);
  explicit LiveRimud(const std::string& stem, const std::string& extra_config = "")
      : LiveRimud(stem, LiveRimudOptions{extra_config, 0, {}, RunningProcess::Stderr::file}) {}
  // Stops the feeder, closes the bus, kills rimud if it still runs, removes the directory.
  ~LiveRimud();
  LiveRimud(const LiveRimud&) = delete;
  LiveRimud& operator=(const LiveRimud&) = delete;

  RunningProcess& daemon() { return *daemon_; }
  const std::string& dir() const { return dir_; }
  const std::string& config_path() const { return config_; }
  const std::string& base_config() const { return base_config_; }
  const std::string& socket_path() const { return socket_; }

  // The bus's writing end, opened at the first call once rimud has opened the FIFO (a plain
  // open would block for ever on a rimud that died at start); throws with rimud's stderr if
  // that does not happen within 10 s.
  int bus_writer();
  // Runs feeder(bus_writer(), stop) on a thread; stop becomes true at stop_feeding().
  void start_feeding(std::function<void(int writer, const std::atomic<bool>& stop)> feeder);
  // Waits for the feeder to return on its own.
  void finish_feeding();
  void stop_feeding();

  // One request's reply, skipping pushed objects of other classes; an empty object if the
  // reply did not come.
  static nlohmann::json ask(LineClient& client, const std::string& request, const std::string& reply_class);

 private:
  std::string dir_, fifo_, socket_, config_, base_config_;
  std::unique_ptr<RunningProcess> daemon_;
  int writer_ = -1;
  std::atomic<bool> stop_{false};
  std::thread feeder_;
};

}  // namespace rimu::test
