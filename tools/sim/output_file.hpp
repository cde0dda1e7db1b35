#pragma once
// An output that appears whole or not at all: written to a temporary file beside the target
// and renamed over it on commit(), removed if the run fails. "-" is standard output; a target
// that exists and is not a regular file (/dev/null, a FIFO) is written in place.

#include <fstream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>

namespace rimu::sim {

class OutputError : public std::runtime_error {
 public:
  enum class Stage : std::uint8_t { create, write };
  OutputError(Stage stage, const std::string& what) : std::runtime_error(what), stage_(stage) {}
  Stage stage() const { return stage_; }

 private:
  Stage stage_;
};

class OutputFile {
 public:
  static constexpr std::size_t kBufferBytes = std::size_t{1} << 20U;

  // Throws OutputError(create) naming the path when it cannot be written.
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::ostream& stream() { return *out_; }
  const std::string& path() const { return path_; }
  // Flushes and moves the file into place. Throws OutputError(write) naming the path.
  void commit();

 private:
  std::string path_;
  std::string temp_path_;  // empty when written in place
  std::unique_ptr<char[]> buffer_;
  std::ofstream file_;
  std::ostream* out_ = nullptr;
  bool committed_ = false;
};

}  // namespace rimu::sim
