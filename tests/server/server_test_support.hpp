// Test support for the health server's own tests: a scripted HealthProvider (the server's
// collaborator; the daemon's end-to-end tests use the real pipeline), the io_context on a
// thread, a blocking line client over real sockets, and throwaway system accounts.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

#include "daemon/server/health_server.hpp"

namespace rimu::daemon::testing {

// Answers with objects that carry a request counter, so a test can tell one reply from the
// next; records every reset it was asked for. The server calls it on the io thread while a
// test sets its script from the main thread, so the scalars a test sets are atomics (a
// rimuctl run between the write and the read gives no happens-before TSan can see); `resets`
// is read through IoThread::run.
class ScriptedHealthProvider final : public HealthProvider {
 public:
  nlohmann::json health() override;
  nlohmann::json stats() override;
  nlohmann::json config() override;
  ResetOutcome reset(int sensor_id_1based, const PeerCredentials& peer) override;

  std::atomic<int> sensor_count{7};
  std::atomic<std::uint64_t> epoch{0};
  std::atomic<int> health_calls{0};
  struct ResetCall {
    int sensor;
    PeerCredentials peer;
  };
  std::vector<ResetCall> resets;
  std::atomic<bool> throw_on_stats{false};
};

nlohmann::json health_object(std::uint64_t epoch, std::size_t padding_bytes = 0);

// The io_context runs on its own thread; calls into the server are posted to it.
class IoThread {
 public:
  IoThread();
  ~IoThread();
  boost::asio::io_context& io() { return io_; }
  // Runs f on the io thread and waits for it (exceptions are rethrown here).
  template <typename F>
  auto run(F&& f) -> decltype(f()) {
    std::packaged_task<decltype(f())()> task(std::forward<F>(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }
  // Stops the thread (so the process can fork safely) and starts it again after `f`.
  void paused(const std::function<void()>& f);

 private:
  void launch();
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::thread thread_;
};

// A blocking client with timeouts, over a real Unix or TCP socket.
class LineClient {
 public:
  static LineClient connect_unix(const std::string& path);
  static LineClient connect_tcp(const std::string& address, std::uint16_t port);
  LineClient(LineClient&& other) noexcept;
  LineClient& operator=(LineClient&& other) noexcept;
  LineClient(const LineClient&) = delete;
  ~LineClient();

  void send(const std::string& bytes);
  // The next line (without newline); nullopt on timeout or end of stream.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  nlohmann::json read_json(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  // true once the server has read every byte sent so far, for a test that must know a partial
  // line arrived on its own before sending the rest. Unix sockets only: their sent bytes stay
  // charged to the sender (SIOCOUTQ) until the receiver reads them.
  bool wait_read_by_server(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  // true once the server has closed the connection (reads give EOF or ECONNRESET).
  bool wait_closed(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  void set_receive_buffer(int bytes);
  int fd() const { return fd_; }

 private:
  explicit LineClient(int fd) : fd_(fd) {}
  int fd_ = -1;
  std::string buffer_;
  bool eof_ = false;
};

// Waits until predicate() holds, polling; false on timeout. Only for state owned by another
// thread (client_count), never as a performance measure.
bool eventually(const std::function<bool()>& predicate, std::chrono::milliseconds timeout = std::chrono::seconds(5));

// A fresh directory under /tmp, removed with everything in it at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// System accounts for the authorisation tests (root only: useradd/groupadd). Idempotent and
// tolerant of a parallel test creating the same account.
uid_t ensure_test_user(const std::string& name);
gid_t ensure_test_group(const std::string& name);
void ensure_user_in_group(const std::string& user, const std::string& group);
void run_as_root_ignoring_errors(const std::string& command);

// Forks; the child becomes `uid` (with the user's groups), runs `body` and exits with its
// return value. The caller must have no other threads running (see IoThread::paused).
pid_t fork_as_user(uid_t uid, const std::function<int()>& body);
// Forks; the child enters a user namespace of its own in which it is uid 0 and gid 0, mapped
// to this process's ids (the one mapping an unprivileged process may write without
// newuidmap), runs `body` and exits with its return value, or with kNoUserNamespace if the
// kernel refuses the namespace. So a non-root run can check what root sees of itself; it
// cannot become a second user. The caller must have no other threads running.
constexpr int kNoUserNamespace = 125;
pid_t fork_as_namespace_root(const std::function<int()>& body);
int wait_exit_status(pid_t child, std::chrono::milliseconds timeout = std::chrono::seconds(10));

std::string group_name(gid_t gid);

}  // namespace rimu::daemon::testing
