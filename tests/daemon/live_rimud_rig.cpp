#include "live_rimud_rig.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>

namespace rimu::test {
namespace {

std::string with_dir(std::string text, const std::string& dir) {
  for (std::size_t at = text.find("@DIR@"); at != std::string::npos; at = text.find("@DIR@", at + dir.size())) {
    text.replace(at, 5, dir);
  }
  return text;
}

// The environment and the file-size limit are the test process's own, so they are set around
// the spawn of rimud only and put back afterwards.
class EnvironmentFor {
 public:
  explicit EnvironmentFor(const std::vector<std::pair<std::string, std::string>>& variables) {
    for (const auto& [name, value] : variables) {
      const char* old = std::getenv(name.c_str());
      saved_.emplace_back(name, old != nullptr ? std::optional<std::string>(old) : std::nullopt);
      ::setenv(name.c_str(), value.c_str(), 1);
    }
  }
  ~EnvironmentFor() {
    for (const auto& [name, old] : saved_) {
      if (old) {
        ::setenv(name.c_str(), old->c_str(), 1);
      } else {
        ::unsetenv(name.c_str());
      }
    }
  }
  EnvironmentFor(const EnvironmentFor&) = delete;
  EnvironmentFor& operator=(const EnvironmentFor&) = delete;

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

class FileSizeLimitFor {
 public:
  explicit FileSizeLimitFor(rlim_t bytes) : active_(bytes != 0) {
    if (!active_) return;
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    const rlimit limited{bytes, saved_.rlim_max};
    if (::setrlimit(RLIMIT_FSIZE, &limited) != 0) {
      throw std::runtime_error(std::string("setrlimit(RLIMIT_FSIZE): ") + std::strerror(errno));
    }
  }
  ~FileSizeLimitFor() {
    if (active_) ::setrlimit(RLIMIT_FSIZE, &saved_);
  }
  FileSizeLimitFor(const FileSizeLimitFor&) = delete;
  FileSizeLimitFor& operator=(const FileSizeLimitFor&) = delete;

 private:
  bool active_;
  rlimit saved_{};
};

}  // namespace

LiveRimud::LiveRimud(const std::string& stem, LiveRimudOptions options)
    : dir_(make_temp_dir(stem)),
      fifo_(dir_ + "/bus.fifo"),
      socket_(dir_ + "/rimud.sock"),
      config_(dir_ + "/rimud.toml") {
  if (::mkfifo(fifo_.c_str(), 0600) != 0) {
    throw std::runtime_error("mkfifo " + fifo_ + ": " + std::strerror(errno));
  }
  base_config_ = "[[source]]\nkind = \"virtual\"\npath = \"" + fifo_ + "\"\nname = \"vbus0\"\n[socket]\npath = \"" +
                 socket_ + "\"\n" + with_dir(options.extra_config, dir_);
  write_file(config_, base_config_);
  const EnvironmentFor environment(options.environment);
  const FileSizeLimitFor limit(options.file_size_limit_bytes);
  daemon_ =
      std::make_unique<RunningProcess>(std::vector<std::string>{RIMUD_BINARY, "--config", config_}, options.stderr_to);
}

LiveRimud::~LiveRimud() {
  stop_feeding();
  if (writer_ >= 0) ::close(writer_);
  daemon_.reset();
  (void)std::system(("rm -rf '" + dir_ + "'").c_str());
}

int LiveRimud::bus_writer() {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (writer_ < 0) {
    // ENXIO: no reader yet (fifo(7)); the descriptor is made blocking again for the feeder.
    writer_ = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (writer_ >= 0) {
      ::fcntl(writer_, F_SETFL, ::fcntl(writer_, F_GETFL) & ~O_NONBLOCK);
      break;
    }
    if (errno != ENXIO) throw std::runtime_error("open " + fifo_ + ": " + std::strerror(errno));
    if (daemon_->wait(20) != -1 || std::chrono::steady_clock::now() > until) {
      throw std::runtime_error("rimud did not open its bus " + fifo_ + " within 10 s:\n" + daemon_->err());
    }
  }
  return writer_;
}

void LiveRimud::start_feeding(std::function<void(int writer, const std::atomic<bool>& stop)> feeder) {
  const int writer = bus_writer();
  feeder_ = std::thread([this, writer, feeder = std::move(feeder)] { feeder(writer, stop_); });
}

void LiveRimud::finish_feeding() {
  if (feeder_.joinable()) feeder_.join();
}

void LiveRimud::stop_feeding() {
  stop_ = true;
  finish_feeding();
}

nlohmann::json LiveRimud::ask(LineClient& client, const std::string& request, const std::string& reply_class) {
  client.send(request + "\n");
  for (int i = 0; i < 500; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    nlohmann::json j = nlohmann::json::parse(line);
    if (j.value("class", "") == reply_class) return j;
  }
  return nlohmann::json::object();
}

}  // namespace rimu::test
