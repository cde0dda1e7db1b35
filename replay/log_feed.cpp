#include "replay/log_feed.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace rimu::replay {
namespace {

// A pipe's buffer is 64 KiB unless raised: the writer then blocks every ~1,600 lines and
// the reader wakes as often, and on a loaded machine each wake-up waits for a core. A
// megabyte (Linux's default pipe-max-size for unprivileged users) lets both ends run
// ~25,000 lines between waits.
constexpr int kPipeBytes = 1 << 20;

std::string errno_text() { return std::generic_category().message(errno); }

}  // namespace

LogFeed::LogFeed(const std::string& path, std::function<int(std::string_view)> source_for)
    : path_(path), source_for_(std::move(source_for)) {
  // Non-blocking: opening a FIFO for reading would otherwise wait for its writer here, before
  // the health socket is up; the feed's thread waits for it instead, in poll().
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot open candump log " + path + ": " + errno_text());
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw std::runtime_error("cannot open candump log " + path + ": it is a directory");
  }
  awaiting_writer_ = S_ISFIFO(st.st_mode);
  if (awaiting_writer_) (void)::fcntl(fd_, F_SETPIPE_SZ, kPipeBytes);  // best effort: 64 KiB still works
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    ::close(fd_);
    throw std::runtime_error("replay of " + path + ": eventfd: " + errno_text());
  }
  for (std::size_t i = 0; i < kBatches; ++i) {
    auto batch = std::make_unique<FeedBatch>();
    batch->records.reserve(kBatchRecords);
    free_.push_back(std::move(batch));
  }
}

LogFeed::~LogFeed() {
  stop();
  ::close(fd_);
  ::close(wake_fd_);
}

void LogFeed::start(std::function<void()> ready) {
  ready_ = std::move(ready);
  // The thread starts with every signal blocked, so that signals go to the io_context's
  // thread, where rimud handles them (SIGTERM ends a replay).
  sigset_t all;
  sigset_t before;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, &before);
  try {
    thread_ = std::thread([this] { run(); });
  } catch (...) {
    pthread_sigmask(SIG_SETMASK, &before, nullptr);
    throw;
  }
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
}

void LogFeed::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  freed_.notify_all();
  const std::uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
  if (thread_.joinable()) thread_.join();
}

std::unique_ptr<FeedBatch> LogFeed::take() {
  const std::lock_guard lock(mutex_);
  if (full_.empty()) {
    consumer_waiting_ = true;
    return nullptr;
  }
  std::unique_ptr<FeedBatch> batch = std::move(full_.front());
  full_.pop_front();
  return batch;
}

void LogFeed::recycle(std::unique_ptr<FeedBatch> batch) {
  batch->records.clear();
  {
    const std::lock_guard lock(mutex_);
    free_.push_back(std::move(batch));
  }
  freed_.notify_one();
}

bool LogFeed::acquire() {
  if (filling_) return true;
  std::unique_lock lock(mutex_);
  freed_.wait(lock, [this] { return stopping_ || !free_.empty(); });
  if (stopping_) return false;
  filling_ = std::move(free_.front());
  free_.pop_front();
  return true;
}

void LogFeed::publish() {
  filling_->counts = reader_->counts();
  bool wake = false;
  {
    const std::lock_guard lock(mutex_);
    full_.push_back(std::move(filling_));
    wake = consumer_waiting_;
    consumer_waiting_ = false;
  }
  if (wake && ready_) ready_();
}

bool LogFeed::wait_readable() {
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  for (;;) {
    if (::poll(fds, 2, -1) >= 0) break;
    if (errno != EINTR) {
      read_error_ = "poll: " + errno_text();
      return false;
    }
  }
  return (fds[1].revents & POLLIN) == 0;
}

std::size_t LogFeed::read_some(char* buffer, std::size_t capacity) {
  // A FIFO whose writer has not come yet reads as its end: wait for the writer first (poll
  // reports nothing until a writer has written or come and gone).
  if (awaiting_writer_) {
    awaiting_writer_ = false;
    if (!wait_readable()) return 0;
  }
  for (;;) {
    const ssize_t got = ::read(fd_, buffer, capacity);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno == EINTR) continue;
    if (errno != EAGAIN) {
      read_error_ = errno_text();
      return 0;
    }
    // The input has nothing more for now: what is read so far goes to the replay before
    // the wait, however little (a slow writer's frames are not held back for a batch).
    if (filling_ && !filling_->records.empty()) publish();
    if (!wait_readable()) return 0;
  }
}

void LogFeed::run() {
  CandumpReader reader([this](char* buffer, std::size_t capacity) { return read_some(buffer, capacity); }, path_);
  reader_ = &reader;
  CandumpRecord record;
  for (;;) {
    const bool got = reader.next(record);
    if (stopping_) return;
    if (!got) break;
    if (!acquire()) return;
    filling_->records.push_back(FeedRecord{record.time_ns, source_for_(record.interface), record.frame});
    if (filling_->records.size() >= kBatchRecords) publish();
  }
  if (!acquire()) return;
  filling_->last = true;
  filling_->problems = reader.problems();
  filling_->read_error = read_error_;
  publish();
}

}  // namespace rimu::replay
