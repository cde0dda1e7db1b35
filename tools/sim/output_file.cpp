#include "tools/sim/output_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <system_error>

namespace rimu::sim {
namespace fs = std::filesystem;

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (path_ == "-") {
    out_ = &std::cout;
    return;
  }
  std::error_code ec;
  const fs::file_status st = fs::status(path_, ec);
  if (fs::is_directory(st)) throw OutputError(OutputError::Stage::create, path_ + ": is a directory");
  const bool in_place = fs::exists(st) && !fs::is_regular_file(st);
  const std::string target = in_place ? path_ : path_ + ".rimu-sim-" + std::to_string(::getpid()) + ".tmp";
  if (!in_place) temp_path_ = target;
  buffer_ = std::make_unique<char[]>(kBufferBytes);
  // The buffer must be set before open() to take effect with libstdc++.
  file_.rdbuf()->pubsetbuf(buffer_.get(), static_cast<std::streamsize>(kBufferBytes));
  file_.open(target, std::ios::binary | std::ios::trunc);
  if (!file_) {
    const int err = errno;
    temp_path_.clear();
    throw OutputError(OutputError::Stage::create, path_ + ": cannot create: " + std::generic_category().message(err));
  }
  out_ = &file_;
}

OutputFile::~OutputFile() {
  if (!committed_ && !temp_path_.empty()) {
    file_.close();
    std::remove(temp_path_.c_str());
  }
}

void OutputFile::commit() {
  out_->flush();
  if (!*out_) throw OutputError(OutputError::Stage::write, path_ + ": write failed");
  if (out_ == &file_) {
    file_.close();
    if (file_.fail()) throw OutputError(OutputError::Stage::write, path_ + ": write failed on close");
  }
  if (!temp_path_.empty()) {
    std::error_code ec;
    fs::rename(temp_path_, path_, ec);
    if (ec)
      throw OutputError(OutputError::Stage::write, path_ + ": cannot move the output into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace rimu::sim
