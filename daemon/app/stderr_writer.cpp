#include "daemon/app/stderr_writer.hpp"

#include <unistd.h>

#include <cerrno>
#include <iostream>
#include <string_view>

namespace rimu::daemon {
namespace {

// Writes all of it, or gives up on an error other than EINTR (a closed pipe, EPIPE with
// SIGPIPE ignored): a log that cannot be written must not stop the daemon.
bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

}  // namespace

StderrWriter::StderrWriter(int fd, std::size_t queue_bytes) : fd_(fd), queue_bytes_(queue_bytes) {
  line_.reserve(1024);
  queued_.reserve(queue_bytes_);
  writing_.reserve(queue_bytes_);
  thread_ = std::thread([this] { run(); });
  previous_ = std::cerr.rdbuf(this);
}

StderrWriter::~StderrWriter() {
  std::cerr.rdbuf(previous_);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!line_.empty()) {
      // A last line without its '\n' still goes out: at shutdown it may wait for room.
      line_ += '\n';
      room_.wait(lock, [this] { return queued_.size() + line_.size() <= queue_bytes_; });
      queue_line_locked();
    }
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

StderrWriter::int_type StderrWriter::overflow(int_type ch) {
  if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
  const char c = traits_type::to_char_type(ch);
  xsputn(&c, 1);
  return ch;
}

std::streamsize StderrWriter::xsputn(const char* s, std::streamsize n) {
  bool queued = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::string_view rest(s, static_cast<std::size_t>(n));
    while (!rest.empty()) {
      const std::string_view::size_type nl = rest.find('\n');
      if (nl == std::string_view::npos) {
        line_.append(rest);
        break;
      }
      line_.append(rest.substr(0, nl + 1));
      rest.remove_prefix(nl + 1);
      queue_line_locked();
      queued = true;
    }
  }
  if (queued) wake_.notify_one();
  return n;
}

// line_ holds one whole line: into the queue, or dropped and counted when it has no room.
void StderrWriter::queue_line_locked() {
  if (queued_.size() + line_.size() > queue_bytes_) {
    ++dropped_lines_;
  } else {
    queued_ += line_;
    ++queued_lines_;
  }
  line_.clear();
}

void StderrWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return !queued_.empty() || stopping_; });
    if (queued_.empty()) return;
    writing_.swap(queued_);
    room_.notify_all();
    const std::uint64_t dropped = dropped_lines_ - dropped_reported_;
    dropped_reported_ = dropped_lines_;
    lock.unlock();
    bool ok = write_all(fd_, writing_);
    if (dropped != 0) {
      // After the lines that did fit: the gap sits where the drops happened, or after it.
      const std::string notice =
          "rimud: " + std::to_string(dropped) + " log lines dropped: stderr (the journal) did not keep up\n";
      ok = write_all(fd_, notice) && ok;
    }
    writing_.clear();
    lock.lock();
    if (!ok) ++write_errors_;
  }
}

std::uint64_t StderrWriter::lines_queued() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queued_lines_;
}

std::uint64_t StderrWriter::lines_dropped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return dropped_lines_;
}

nlohmann::json StderrWriter::stats_object() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return nlohmann::json{{"lines", queued_lines_},
                        {"lines_dropped", dropped_lines_},
                        {"queued_bytes", queued_.size()},
                        {"write_errors", write_errors_}};
}

}  // namespace rimu::daemon
