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
  // The file may be new: its name must survive a power cut as well as its data.
  sync_directory();
  return true;
}

void RotatingFile::sync_directory() {
  const std::string::size_type slash = path_.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path_.substr(0, slash);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return;  // not ours to fail on: the file itself is open
  if (::fsync(dfd) != 0 && errno != EINVAL && errno != EROFS) {
    ++stats_.sync_errors;
    stats_.last_error = dir + ": cannot sync the directory: " + std::generic_category().message(errno);
  }
  ::close(dfd);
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
  buffer(bytes);
}

void RotatingFile::append_lines(std::string_view lines) {
  if (max_bytes_ == 0 || size_ + lines.size() <= max_bytes_) {
    buffer(lines);
    return;
  }
  // The limit falls inside: line by line, so the rotation comes between two lines.
  while (!lines.empty()) {
    const std::string_view::size_type end = lines.find('\n');
    const std::size_t length = end == std::string_view::npos ? lines.size() : end + 1;
    append(lines.substr(0, length));
    lines.remove_prefix(length);
  }
}

void RotatingFile::buffer(std::string_view bytes) {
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

bool RotatingFile::sync() {
  flush();
  if (fd_ < 0) return false;
  if (::fdatasync(fd_) != 0) {
    ++stats_.sync_errors;
    stats_.last_error = path_ + ": fdatasync failed: " + std::generic_category().message(errno);
    return false;
  }
  ++stats_.syncs;
  return true;
}

void RotatingFile::reopen() {
  sync();  // the old file (logrotate's now) complete on the disk before it is let go
  close();
  ++stats_.reopens;
  size_ = 0;
  open();
}

void RotatingFile::rotate() {
  // On the disk before it is renamed: a power cut after the rename must not find path.1
  // short of lines the new path no longer has.
  sync();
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
  open();  // syncs the directory: the renames and the new name together
}

}  // namespace rimu::daemon
