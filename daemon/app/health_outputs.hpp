#pragma once
// Where each epoch's health goes: on a change, one HEALTH object to every output (the
// replay's JSON Lines on stdout, the recorder's journal, the socket's watchers) and an entry
// per sensor that changed to journald (under systemd); on other epochs, only to the socket
// (watchers with an "epochs":N cadence), and only when a client is connected, so an idle
// daemon builds no JSON. The socket server queues per client with a
// bound, so a slow client never holds the pipeline up.

#include <cstdio>

#include <nlohmann/json.hpp>

#include "daemon/pipeline/pipeline.hpp"
#include "daemon/recorder/recorder.hpp"
#include "daemon/server/health_server.hpp"
#include "daemon/service/health_journal.hpp"

namespace rimu::daemon {

class HealthOutputs {
 public:
  explicit HealthOutputs(const Pipeline& pipeline) : pipeline_(pipeline) {}

  void write_lines_to(std::FILE* out) { lines_ = out; }
  void record_to(Recorder* recorder) { recorder_ = recorder; }
  void publish_to(HealthServer* server) { server_ = server; }
  void journal_to(HealthJournal* journal) { journal_ = journal; }

  void on_epoch(const EpochReport& report);
  // The last word: the current HEALTH to the line output, the journal and every watcher
  // (replay end, shutdown), so that the last line of each is the final state.
  void write_final();

  std::uint64_t lines_written() const { return lines_written_; }

 private:
  void write_line(const nlohmann::json& health);

  const Pipeline& pipeline_;
  std::FILE* lines_ = nullptr;
  Recorder* recorder_ = nullptr;
  HealthServer* server_ = nullptr;
  HealthJournal* journal_ = nullptr;
  std::uint64_t lines_written_ = 0;
  std::string line_;
};

}  // namespace rimu::daemon
