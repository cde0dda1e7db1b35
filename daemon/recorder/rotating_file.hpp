#pragma once
// An append-only log file that the daemon writes through its own buffer: rotated by size
// (path -> path.1 -> ... -> path.N, the oldest dropped), flushed when told or when the buffer
// fills, synced to the disk when told (sync(): fdatasync, the recorder's flush interval),
// reopened on SIGHUP (after logrotate moved it). A file that cannot be opened or written
// never stops the daemon: the data is dropped, counted, and the error kept for STATS; the
// next flush tries to open it again. Every call may block on the disk: the recorder makes
// them on its writer thread only (recorder_writer.hpp).
//
// Power cuts: a rotated file is synced before it is renamed, and the directory is synced
// after every rename and create, so a cut at any point leaves each line in exactly one file.

#include <cstdint>
#include <string>
#include <string_view>

namespace rimu::daemon {

struct RotatingFileStats {
  std::uint64_t bytes_written = 0;  // to the kernel
  std::uint64_t bytes_dropped = 0;  // lost to open or write errors
  std::uint64_t rotations = 0;
  std::uint64_t reopens = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t syncs = 0;        // fdatasync calls that succeeded
  std::uint64_t sync_errors = 0;  // fdatasync (or the directory's fsync) failures
  std::string last_error;         // empty when the last operation succeeded
};

class RotatingFile {
 public:
  static constexpr std::size_t kBufferBytes = std::size_t{256} * 1024;

  // max_bytes 0 = never rotate. keep = rotated files kept (>= 1 when rotating).
  RotatingFile(std::string path, std::uint64_t max_bytes, int keep);
  ~RotatingFile();  // flushes
  RotatingFile(const RotatingFile&) = delete;
  RotatingFile& operator=(const RotatingFile&) = delete;

  // Buffers; writes out when the buffer is full. Rotation happens between writes, so a
  // line (one append) is never split across two files.
  void append(std::string_view bytes);
  // Many whole lines at once ('\n'-terminated): rotation still falls between two lines.
  void append_lines(std::string_view lines);
  void flush();
  // flush, then fdatasync: what was appended so far survives a power cut. False on failure
  // (counted in sync_errors, the reason in last_error).
  bool sync();
  void reopen();  // flush, close, open the path anew (SIGHUP)

  const std::string& path() const { return path_; }
  bool is_open() const { return fd_ >= 0; }
  std::uint64_t current_size() const { return size_; }
  const RotatingFileStats& stats() const { return stats_; }

 private:
  bool open();
  void close();
  void rotate();
  void buffer(std::string_view bytes);
  void write_out(std::string_view bytes);
  void sync_directory();

  std::string path_;
  std::uint64_t max_bytes_;
  int keep_;
  int fd_ = -1;
  std::uint64_t size_ = 0;  // of the open file, buffered bytes included
  std::string buffer_;
  RotatingFileStats stats_;
};

}  // namespace rimu::daemon
