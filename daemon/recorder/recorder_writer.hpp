#pragma once
// The recorder's disk side, on a thread of its own: the thread that receives frames fills a
// batch of whole lines in memory and hands it over; this thread writes it, rotates, reopens
// and syncs (fdatasync) the files. A slow or stalled disk (an SD card, eMMC garbage
// collection) then never holds up frame reception or the epochs.
//
// The batches come from a fixed pool, allocated once: when every batch is queued (the disk
// has not kept up for a whole pool's worth) a line is refused, and the caller counts it as
// dropped. Nothing is ever dropped silently, and what is queued is written in order.
//
// Thread use: the constructor, the destructor and every public member but snapshot() are
// called from one thread (the daemon's io thread); snapshot() from any.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/recorder/rotating_file.hpp"

namespace rimu::daemon {

struct RecorderFileSnapshot {
  bool present = false;  // false: this log is not configured
  std::string path;
  bool open = false;
  std::uint64_t size = 0;
  RotatingFileStats stats;
};

struct RecorderWriterSnapshot {
  RecorderFileSnapshot frames;
  RecorderFileSnapshot journal;
  std::size_t batches = 0;            // the pool
  std::size_t queued = 0;             // handed over, not yet written
  std::size_t queued_high_water = 0;  // the most ever queued at once
  std::uint64_t batches_written = 0;
  std::uint64_t syncs = 0;       // sync rounds completed (both files)
  std::int64_t sync_max_ns = 0;  // the slowest round: write out + fdatasync
  std::int64_t sync_last_ns = 0;
};

class RecorderWriter {
 public:
  static constexpr std::size_t kDefaultBatches = 32;
  static constexpr std::size_t kDefaultBatchBytes = std::size_t{64} * 1024;

  // Either file may be null (that log is not recorded). batch_bytes bounds the frames and
  // the journal part of a batch each; a line longer than that is refused.
  RecorderWriter(std::unique_ptr<RotatingFile> frames, std::unique_ptr<RotatingFile> journal,
                 std::size_t batches = kDefaultBatches, std::size_t batch_bytes = kDefaultBatchBytes);
  ~RecorderWriter();  // drains everything handed over and queued, syncs, joins
  RecorderWriter(const RecorderWriter&) = delete;
  RecorderWriter& operator=(const RecorderWriter&) = delete;

  // Where the next frame line goes: the current batch's frame text, with room for at least
  // max_line more bytes (so appending never reallocates). Null when the pool is exhausted:
  // the line is to be dropped. O(1); takes the lock only when the batch is full.
  std::string* frame_room(std::size_t max_line);
  // The same for the journal.
  std::string* journal_room(std::size_t max_line);

  // Hands the current batch over and asks for both files to be written and synced after
  // it (the flush interval's tick). Never waits.
  void sync();
  // Hands the current batch over and asks for both files to be reopened after it (SIGHUP).
  void reopen();
  // sync(), then waits until the writer has written and synced everything handed over.
  void drain();

  RecorderWriterSnapshot snapshot() const;

 private:
  struct Batch {
    std::string frames;
    std::string journal;
    bool sync_after = false;
    bool reopen_after = false;
  };
  std::string* room(std::string Batch::*part, std::size_t max_line);
  // With the lock held: queues the current batch and takes a free one; false when none is
  // free (the current batch stays).
  bool hand_off_locked();
  void mark_locked(bool Batch::*flag);
  void run();
  void write(Batch& b, bool sync, bool reopen);
  void sync_files();
  void reopen_files();
  void take_snapshot_locked();

  std::unique_ptr<RotatingFile> frames_;
  std::unique_ptr<RotatingFile> journal_;
  std::size_t batch_bytes_;
  std::vector<Batch> pool_;
  // Two rings of pool indices, both of the pool's size.
  std::vector<std::size_t> queued_;
  std::size_t queued_head_ = 0;
  std::size_t queued_count_ = 0;
  std::vector<std::size_t> free_;
  std::size_t free_count_ = 0;
  std::size_t current_ = 0;  // filled by the io thread; in neither ring

  mutable std::mutex mutex_;
  std::condition_variable work_;  // the writer waits for batches
  std::condition_variable done_;  // drain() and a full pool wait for the writer
  bool stopping_ = false;
  bool pending_sync_ = false;  // asked for while no batch was free
  bool pending_reopen_ = false;
  std::uint64_t handed_ = 0;   // batches handed over
  std::uint64_t written_ = 0;  // batches the writer has finished with (flags included)
  RecorderWriterSnapshot snapshot_;
  std::thread thread_;
};

}  // namespace rimu::daemon
