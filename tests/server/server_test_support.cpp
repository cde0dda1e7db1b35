#include "tests/server/server_test_support.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sched.h>
#include <grp.h>
#include <netinet/in.h>
#include <linux/sockios.h>
#include <poll.h>
#include <pwd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace rimu::daemon::testing {

nlohmann::json health_object(std::uint64_t epoch, std::size_t padding_bytes) {
  nlohmann::json sensors = nlohmann::json::array();
  for (int id = 1; id <= 7; ++id) {
    sensors.push_back({{"id", id},
                       {"state", id == 3 ? "faulty" : "ok"},
                       {"reason", id == 3 ? "parity_single" : "none"},
                       {"since", "2025-12-06T05:46:40.123456Z"},
                       {"fault_estimate", id == 3 ? 0.42 : 0.0}});
  }
  nlohmann::json object{{"class", "HEALTH"},
                        {"time", "2025-12-06T05:46:40.123456Z"},
                        {"epoch", epoch},
                        {"detector", "modified-epsa"},
                        {"method", "modified-epsa"},
                        {"sensors", sensors},
                        {"fault", {{"capability", "single_and_double"}, {"not_isolable", false}}},
                        {"specific_force", {0.01, -0.02, 9.81}},
                        {"bus", {{"state", "error_active"}}}};
  if (padding_bytes > 0) object["padding"] = std::string(padding_bytes, 'x');
  return object;
}

nlohmann::json ScriptedHealthProvider::health() {
  ++health_calls;
  return health_object(epoch.load());
}

nlohmann::json ScriptedHealthProvider::stats() {
  if (throw_on_stats) throw std::runtime_error("counters unavailable");
  return {{"class", "STATS"}, {"epochs", epoch.load()}, {"frames", {{"sample", 1234}, {"error", 0}}}};
}

nlohmann::json ScriptedHealthProvider::config() {
  return {{"class", "CONFIG"}, {"source", {{"kind", "socketcan"}, {"interface", "can0"}}}};
}

ResetOutcome ScriptedHealthProvider::reset(int sensor_id_1based, const PeerCredentials& peer) {
  const int count = sensor_count.load();
  if (sensor_id_1based > count) {
    return {false, "no sensor " + std::to_string(sensor_id_1based) + " (there are " + std::to_string(count) + ")"};
  }
  resets.push_back({sensor_id_1based, peer});
  return {true, "sensor " + std::to_string(sensor_id_1based) +
                    " reset: faulty -> settling (judged again at its next fresh epoch)"};
}

IoThread::IoThread() : work_(boost::asio::make_work_guard(io_)) { launch(); }

IoThread::~IoThread() {
  io_.stop();
  if (thread_.joinable()) thread_.join();
}

void IoThread::launch() {
  thread_ = std::thread([this] { io_.run(); });
}

void IoThread::paused(const std::function<void()>& f) {
  io_.stop();
  thread_.join();
  f();
  io_.restart();
  launch();
}

LineClient LineClient::connect_unix(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "socket");
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int e = errno;
    close(fd);
    throw std::system_error(e, std::generic_category(), "connect " + path);
  }
  return LineClient(fd);
}

LineClient LineClient::connect_tcp(const std::string& address_text, std::uint16_t port) {
  const bool v6 = address_text.find(':') != std::string::npos;
  const int fd = socket(v6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "socket");
  int rc;
  if (v6) {
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_port = htons(port);
    inet_pton(AF_INET6, address_text.c_str(), &a.sin6_addr);
    rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  } else {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    inet_pton(AF_INET, address_text.c_str(), &a.sin_addr);
    rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  }
  if (rc != 0) {
    const int e = errno;
    close(fd);
    throw std::system_error(e, std::generic_category(), "connect " + address_text + ":" + std::to_string(port));
  }
  return LineClient(fd);
}

LineClient::LineClient(LineClient&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), buffer_(std::move(other.buffer_)), eof_(other.eof_) {}

LineClient& LineClient::operator=(LineClient&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    buffer_ = std::move(other.buffer_);
    eof_ = other.eof_;
  }
  return *this;
}

LineClient::~LineClient() {
  if (fd_ >= 0) close(fd_);
}

void LineClient::send(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::system_error(errno, std::generic_category(), "send");
    }
    done += static_cast<std::size_t>(n);
  }
}

std::optional<std::string> LineClient::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return line;
    }
    if (eof_) return std::nullopt;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(left.count()));
    if (ready <= 0) continue;
    char chunk[65536];
    const ssize_t n = recv(fd_, chunk, sizeof(chunk), 0);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      eof_ = true;
      continue;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

nlohmann::json LineClient::read_json(std::chrono::milliseconds timeout) {
  const auto line = read_line(timeout);
  if (!line) throw std::runtime_error("no line from server within timeout (or connection closed)");
  return nlohmann::json::parse(*line);
}

bool LineClient::wait_read_by_server(std::chrono::milliseconds timeout) {
  return eventually(
      [this] {
        int unread = 0;
        return ioctl(fd_, SIOCOUTQ, &unread) == 0 && unread == 0;
      },
      timeout);
}

bool LineClient::wait_closed(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!eof_) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[65536];
    const ssize_t n = recv(fd_, chunk, sizeof(chunk), 0);
    if (n <= 0) eof_ = true;  // data before the close is discarded: only the close matters
  }
  return true;
}

void LineClient::set_receive_buffer(int bytes) { setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes)); }

bool eventually(const std::function<bool()>& predicate, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!predicate()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

TempDir::TempDir() {
  std::string pattern = "/tmp/rimud-server-test-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) throw std::system_error(errno, std::generic_category(), "mkdtemp");
  path_ = pattern;
  // Other test users must be able to reach sockets in here; the socket's own mode decides.
  std::filesystem::permissions(path_, std::filesystem::perms::all);
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

namespace {

void run_account_tool(const std::string& command) {
  // A parallel test may hold the passwd lock: retry a few times, then let the lookup decide.
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (std::system((command + " >/dev/null 2>&1").c_str()) == 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

uid_t ensure_test_user(const std::string& name) {
  if (passwd* p = getpwnam(name.c_str())) return p->pw_uid;
  run_account_tool("useradd --system --no-create-home --shell /usr/sbin/nologin --user-group " + name);
  if (passwd* p = getpwnam(name.c_str())) return p->pw_uid;
  throw std::runtime_error("cannot create test user " + name);
}

gid_t ensure_test_group(const std::string& name) {
  if (group* g = getgrnam(name.c_str())) return g->gr_gid;
  run_account_tool("groupadd --system " + name);
  if (group* g = getgrnam(name.c_str())) return g->gr_gid;
  throw std::runtime_error("cannot create test group " + name);
}

void ensure_user_in_group(const std::string& user, const std::string& group_name_) {
  if (group* g = getgrnam(group_name_.c_str())) {
    for (char** member = g->gr_mem; *member != nullptr; ++member) {
      if (user == *member) return;
    }
  }
  run_account_tool("usermod --append --groups " + group_name_ + " " + user);
}

void run_as_root_ignoring_errors(const std::string& command) {
  (void)std::system((command + " >/dev/null 2>&1").c_str());
}

pid_t fork_as_user(uid_t uid, const std::function<int()>& body) {
  const pid_t child = fork();
  if (child < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (child > 0) return child;
  int status = 100;
  if (passwd* p = getpwuid(uid)) {
    if (initgroups(p->pw_name, p->pw_gid) == 0 && setresgid(p->pw_gid, p->pw_gid, p->pw_gid) == 0 &&
        setresuid(uid, uid, uid) == 0) {
      try {
        status = body();
      } catch (...) {
        status = 101;
      }
    }
  }
  _exit(status);
}

namespace {

bool write_proc_file(const char* path, const std::string& text) {
  const int fd = open(path, O_WRONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool written = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  close(fd);
  return written;
}

}  // namespace

pid_t fork_as_namespace_root(const std::function<int()>& body) {
  const uid_t outer_uid = geteuid();
  const gid_t outer_gid = getegid();
  const pid_t child = fork();
  if (child < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (child > 0) return child;
  // user_namespaces(7): setgroups must be denied before an unprivileged gid_map is written.
  if (unshare(CLONE_NEWUSER) != 0 || !write_proc_file("/proc/self/setgroups", "deny") ||
      !write_proc_file("/proc/self/uid_map", "0 " + std::to_string(outer_uid) + " 1\n") ||
      !write_proc_file("/proc/self/gid_map", "0 " + std::to_string(outer_gid) + " 1\n") || geteuid() != 0) {
    _exit(kNoUserNamespace);
  }
  int status = 100;
  try {
    status = body();
  } catch (...) {
    status = 101;
  }
  _exit(status);
}

int wait_exit_status(pid_t child, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t done = waitpid(child, &status, WNOHANG);
    if (done == child) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (std::chrono::steady_clock::now() > deadline) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string group_name(gid_t gid) {
  if (group* g = getgrgid(gid)) return g->gr_name;
  return std::to_string(gid);
}

}  // namespace rimu::daemon::testing
