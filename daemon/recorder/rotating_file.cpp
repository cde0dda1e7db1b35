#include "daemon/recorder/rotating_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace rimu::daemon {

RotatingFile::RotatingFile(std::string path, std::uint64_t max_bytes, int keep)
    : path_(std::move(path)), max_bytes_(max_bytes), keep_(keep < 1 ? 1 : keep) {
  buffer_.reserve(kBufferBytes);
  open();
}

RotatingFile::~RotatingFile() {
  flush();
  close();
}

bool RotatingFile::open() {
  if (fd_ >= 0) return true;
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fd_ < 0) {
    stats_.last_error = path_ + ": cannot open: " + std::generic_category().message(errno);
    return false;
  }
  struct stat st {};
  size_ = ::fstat(fd_, &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
  size_ += buffer_.size();
  stats_.last_error.clear();
  return true;
}

void RotatingFile::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void RotatingFile::write_out(std::string_view bytes) {
  if (bytes.empty()) return;
  if (fd_ < 0 && !open()) {
    stats_.bytes_dropped += bytes.size();
    return;
  }
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      ++stats_.write_errors;
      stats_.last_error = path_ + ": write failed: " + std::generic_category().message(errno);
      stats_.bytes_dropped += bytes.size();
      // A full disk or a revoked file: close, and try a fresh open at the next flush.
      close();
      return;
    }
    stats_.bytes_written += static_cast<std::uint64_t>(n);
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void RotatingFile::append(std::string_view bytes) {
  if (max_bytes_ != 0 && size_ != 0 && size_ + bytes.size() > max_bytes_) rotate();
  if (buffer_.size() + bytes.size() > kBufferBytes) {
    write_out(buffer_);
    buffer_.clear();
  }
  if (bytes.size() > kBufferBytes) {
    write_out(bytes);
  } else {
    buffer_.append(bytes);
  }
  size_ += bytes.size();
}

void RotatingFile::flush() {
  if (fd_ < 0) open();
  write_out(buffer_);
  buffer_.clear();
}

void RotatingFile::reopen() {
  flush();
  close();
  ++stats_.reopens;
  size_ = 0;
  open();
}

void RotatingFile::rotate() {
  flush();
  close();
  // path.(keep-1) -> path.keep, ..., path -> path.1; rename(2) replaces the oldest.
  for (int i = keep_ - 1; i >= 1; --i) {
    const std::string from = path_ + "." + std::to_string(i);
    const std::string to = path_ + "." + std::to_string(i + 1);
    (void)std::rename(from.c_str(), to.c_str());
  }
  if (std::rename(path_.c_str(), (path_ + ".1").c_str()) != 0 && errno != ENOENT) {
    stats_.last_error = path_ + ": cannot rotate: " + std::generic_category().message(errno);
  }
  ++stats_.rotations;
  size_ = 0;
  open();
}

}  // namespace rimu::daemon
