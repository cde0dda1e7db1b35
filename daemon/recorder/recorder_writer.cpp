#include "daemon/recorder/recorder_writer.hpp"

#include <chrono>

namespace rimu::daemon {
namespace {

void fill(RecorderFileSnapshot& out, const RotatingFile* f) {
  out.present = f != nullptr;
  if (f == nullptr) return;
  out.path = f->path();
  out.open = f->is_open();
  out.size = f->current_size();
  out.stats = f->stats();
}

}  // namespace

RecorderWriter::RecorderWriter(std::unique_ptr<RotatingFile> frames, std::unique_ptr<RotatingFile> journal,
                               std::size_t batches, std::size_t batch_bytes)
    : frames_(std::move(frames)),
      journal_(std::move(journal)),
      batch_bytes_(batch_bytes),
      pool_(batches < 2 ? 2 : batches),
      queued_(pool_.size()),
      free_(pool_.size()) {
  for (Batch& b : pool_) {
    if (frames_) b.frames.reserve(batch_bytes_);
    if (journal_) b.journal.reserve(batch_bytes_);
  }
  current_ = 0;
  for (std::size_t i = 1; i < pool_.size(); ++i) free_[free_count_++] = i;
  snapshot_.batches = pool_.size();
  take_snapshot_locked();
  thread_ = std::thread([this] { run(); });
}

RecorderWriter::~RecorderWriter() {
  drain();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_.notify_one();
  thread_.join();
}

std::string* RecorderWriter::frame_room(std::size_t max_line) { return room(&Batch::frames, max_line); }
std::string* RecorderWriter::journal_room(std::size_t max_line) { return room(&Batch::journal, max_line); }

std::string* RecorderWriter::room(std::string Batch::*part, std::size_t max_line) {
  if (max_line > batch_bytes_) return nullptr;
  std::string* text = &(pool_[current_].*part);
  if (text->size() + max_line <= batch_bytes_) return text;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!hand_off_locked()) return nullptr;
  }
  work_.notify_one();
  return &(pool_[current_].*part);
}

bool RecorderWriter::hand_off_locked() {
  if (free_count_ == 0) return false;
  queued_[(queued_head_ + queued_count_) % queued_.size()] = current_;
  ++queued_count_;
  ++handed_;
  current_ = free_[--free_count_];
  if (queued_count_ > snapshot_.queued_high_water) snapshot_.queued_high_water = queued_count_;
  return true;
}

// The current batch goes over with the flag. When no batch is free (the disk is a whole
// pool behind) the writer takes the request with the next batch it starts on: the queued
// batches are the writer's to read without the lock, so they are not marked.
void RecorderWriter::mark_locked(bool Batch::*flag) {
  if (free_count_ == 0) {
    (flag == &Batch::sync_after ? pending_sync_ : pending_reopen_) = true;
    return;
  }
  pool_[current_].*flag = true;
  hand_off_locked();
}

void RecorderWriter::sync() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    mark_locked(&Batch::sync_after);
  }
  work_.notify_one();
}

void RecorderWriter::reopen() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    mark_locked(&Batch::reopen_after);
  }
  work_.notify_one();
}

void RecorderWriter::drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  // The current batch must go too: wait for a free batch to take its place.
  done_.wait(lock, [this] { return free_count_ > 0; });
  pool_[current_].sync_after = true;
  hand_off_locked();
  const std::uint64_t target = handed_;
  work_.notify_one();
  done_.wait(lock, [this, target] { return written_ >= target; });
}

RecorderWriterSnapshot RecorderWriter::snapshot() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  RecorderWriterSnapshot s = snapshot_;
  s.queued = queued_count_;
  return s;
}

void RecorderWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_.wait(lock, [this] { return queued_count_ > 0 || stopping_; });
    if (queued_count_ == 0) return;  // stopping, and everything written
    const std::size_t index = queued_[queued_head_];
    Batch& b = pool_[index];
    const bool sync = b.sync_after || pending_sync_;
    const bool reopen = b.reopen_after || pending_reopen_;
    b.sync_after = b.reopen_after = pending_sync_ = pending_reopen_ = false;
    lock.unlock();
    write(b, sync, reopen);
    lock.lock();
    queued_head_ = (queued_head_ + 1) % queued_.size();
    --queued_count_;
    free_[free_count_++] = index;
    ++written_;
    ++snapshot_.batches_written;
    take_snapshot_locked();
    done_.notify_all();
  }
}

// Called without the lock: the batch is the writer's until it is back in the free ring.
void RecorderWriter::write(Batch& b, bool sync, bool reopen) {
  if (frames_ && !b.frames.empty()) frames_->append_lines(b.frames);
  if (journal_ && !b.journal.empty()) journal_->append_lines(b.journal);
  b.frames.clear();
  b.journal.clear();
  // Written through to the kernel at once: a crash of the process then loses nothing
  // handed over; only a power cut needs the sync.
  if (sync) {
    sync_files();
  } else {
    if (frames_) frames_->flush();
    if (journal_) journal_->flush();
  }
  if (reopen) reopen_files();
}

void RecorderWriter::sync_files() {
  const auto start = std::chrono::steady_clock::now();
  if (frames_) frames_->sync();
  if (journal_) journal_->sync();
  const auto took_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count();
  const std::lock_guard<std::mutex> lock(mutex_);
  ++snapshot_.syncs;
  snapshot_.sync_last_ns = took_ns;
  if (took_ns > snapshot_.sync_max_ns) snapshot_.sync_max_ns = took_ns;
}

void RecorderWriter::reopen_files() {
  if (frames_) frames_->reopen();
  if (journal_) journal_->reopen();
}

// The file objects belong to the writer thread while it writes; their state is copied
// here, under the lock, for STATS to read from any thread.
void RecorderWriter::take_snapshot_locked() {
  fill(snapshot_.frames, frames_.get());
  fill(snapshot_.journal, journal_.get());
}

}  // namespace rimu::daemon
