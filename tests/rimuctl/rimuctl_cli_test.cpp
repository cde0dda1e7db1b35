// rimuctl as an operator runs it: the real executable, a real socket, a running server.
#include <spawn.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cerrno>
#include <cstring>
#include <regex>
#include <sstream>
#include <system_error>

#include "tests/server/health_server_fixture.hpp"

extern char** environ;

namespace rimu::daemon::testing {
namespace {

using namespace std::chrono_literals;

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

// posix_spawn, not fork: the io_context thread is running.
CommandResult run_command(std::vector<std::string> args, const std::function<void()>& while_running = {}) {
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawn " + args[0]);
  if (while_running) while_running();
  CommandResult run;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_pipes = 2;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (open_pipes > 0 && std::chrono::steady_clock::now() < deadline) {
    if (poll(fds, 2, 100) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      char buffer[4096];
      const ssize_t n = read(fds[i].fd, buffer, sizeof(buffer));
      if (n <= 0) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_pipes;
      } else {
        (i == 0 ? run.out : run.err).append(buffer, static_cast<std::size_t>(n));
      }
    }
  }
  for (auto& f : fds) {
    if (f.fd >= 0) close(f.fd);
  }
  run.status = wait_exit_status(pid);
  return run;
}

class Rimuctl : public HealthServerFixture {
 protected:
  CommandResult rimuctl(std::vector<std::string> args, const std::function<void()>& while_running = {}) {
    args.insert(args.begin(), {RIMUCTL_PATH, "--socket", socket_path()});
    return run_command(std::move(args), while_running);
  }
  CommandResult rimuctl_as(const std::string& user, std::vector<std::string> args) {
    args.insert(args.begin(), {"/usr/bin/setpriv", "--reuid=" + user, "--regid=" + user, "--init-groups", RIMUCTL_PATH,
                               "--socket", socket_path()});
    return run_command(std::move(args));
  }
};

TEST_F(Rimuctl, HealthTable) {
  start_server();
  provider_.epoch = 4321;
  const CommandResult r = rimuctl({"health"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rimud health  epoch 4321"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sensors: 7, 1 faulty (3), 6 ok"), std::string::npos) << r.out;
  // No node table in the scripted CONFIG: CAN ID and sigma are dashes, the row is still whole.
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\n 3  -       FAULTY  parity_single +- +- +- +0.4200 "))) << r.out;
  for (int id = 1; id <= 7; ++id) {
    EXPECT_NE(r.out.find("\n " + std::to_string(id) + "  "), std::string::npos) << "row for sensor " << id;
  }
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(Rimuctl, HealthJsonIsTheObject) {
  start_server();
  provider_.epoch = 17;
  const CommandResult r = rimuctl({"health", "--json"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), health_object(17));
}

TEST_F(Rimuctl, StatsAndConfig) {
  start_server();
  provider_.epoch = 9;
  CommandResult r = rimuctl({"stats"});
  EXPECT_EQ(r.status, 0) << r.err;
  // Keys are padded to the longest one, which grows with STATS: match the spacing loosely.
  EXPECT_TRUE(std::regex_search(r.out, std::regex("(^|\n)rimud stats  epochs 9\n"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\nframes:\n  error +0\n  sample +1234\n"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\nserver:\n(  .*\n)*  clients +1\n"))) << r.out;
  r = rimuctl({"stats", "--json"});
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"]["sample"], 1234);
  r = rimuctl({"config"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("source.interface  can0"), std::string::npos) << r.out;
}

TEST_F(Rimuctl, ResetAllowedAndRefusedByTheDaemon) {
  auto settings = default_settings();
  settings.admin_groups = {group_name(getegid())};
  start_server(settings);
  CommandResult r = rimuctl({"reset", "3"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "sensor 3 reset: faulty -> settling (judged again at its next fresh epoch)\n");
  EXPECT_EQ(io_.run([&] { return provider_.resets.size(); }), 1u);
  r = rimuctl({"reset", "9"});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "rimuctl: rimud at " + socket_path() + ": ?RESET sensor 9: no sensor 9 (there are 7)\n");
}

TEST_F(Rimuctl, ResetByAnotherUserIsRefused) {
  if (geteuid() != 0)
    GTEST_SKIP() << "needs root to create a second user and run rimuctl as it"
                    " (a user namespace without newuidmap maps this one uid only): run as root";
  ensure_test_user("rimud-test-peer");
  auto settings = default_settings();
  settings.unix_mode = 0666;
  start_server(settings);
  const CommandResult r = rimuctl_as("rimud-test-peer", {"reset", "3"});
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("?RESET refused: uid"), std::string::npos) << r.err;
  EXPECT_TRUE(io_.run([&] { return provider_.resets.empty(); }));
}

TEST_F(Rimuctl, WatchPrintsPushedObjects) {
  start_server();
  provider_.epoch = 1;
  std::atomic<bool> finished{false};
  std::thread publisher;
  const CommandResult r = rimuctl({"watch", "--json", "--count", "3"}, [&] {
    // Publish until rimuctl has what it asked for; it may connect at any moment.
    publisher = std::thread([&] {
      for (std::uint64_t epoch = 2; !finished && epoch < 500; ++epoch) {
        publish(health_object(epoch), true, epoch);
        std::this_thread::sleep_for(10ms);
      }
    });
  });
  finished = true;
  publisher.join();
  EXPECT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<std::uint64_t> epochs;
  while (std::getline(lines, line)) epochs.push_back(nlohmann::json::parse(line)["epoch"].get<std::uint64_t>());
  ASSERT_EQ(epochs.size(), 3u) << r.out;
  EXPECT_EQ(epochs[0], 1u);  // the present state first
  EXPECT_LT(epochs[1], epochs[2]);
}

TEST_F(Rimuctl, WatchHumanLines) {
  start_server();
  const CommandResult r = rimuctl({"watch", "--count", "1"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out,
            "2025-12-06T05:46:40.123456Z  epoch 0  1:ok 2:ok 3:FAULTY(parity_single 0.4200) 4:ok 5:ok 6:ok 7:ok"
            "  bus ERROR_ACTIVE\n");
}

TEST_F(Rimuctl, NoDaemonIsAClearError) {
  const std::string path = dir_.file("absent.sock");
  CommandResult r = run_command({RIMUCTL_PATH, "--socket", path, "health"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "rimuctl: cannot connect to " + path +
                       ": No such file or directory (is rimud running? is --socket right?)\n");
  EXPECT_TRUE(r.out.empty());

  // A socket file left behind by a dead daemon.
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  close(fd);
  r = run_command({RIMUCTL_PATH, "--socket", path, "stats"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path + ": Connection refused (the socket file exists but nothing listens"), std::string::npos)
      << r.err;
}

TEST_F(Rimuctl, InaccessibleSocketIsAClearError) {
  if (geteuid() == 0) {
    ensure_test_user("rimud-test-peer");
    start_server();  // 0660, root's group: the test user is outside it
    const CommandResult r = rimuctl_as("rimud-test-peer", {"health"});
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.err, "rimuctl: cannot connect to " + socket_path() +
                         ": Permission denied (ask for membership in the socket's group, e.g. rimud, or use sudo)\n");
  } else {
    auto settings = default_settings();
    settings.unix_mode = 0;
    start_server(settings);
    const CommandResult r = rimuctl({"health"});
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("Permission denied"), std::string::npos) << r.err;
  }
}

TEST_F(Rimuctl, SilentPeerTimesOut) {
  // Listening but never accepting: the connect completes in the backlog, no VERSION comes.
  const std::string path = dir_.file("silent.sock");
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  ASSERT_EQ(listen(fd, 4), 0);
  const CommandResult r = run_command({RIMUCTL_PATH, "--socket", path, "--timeout", "0.3", "health"});
  close(fd);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "rimuctl: no reply from rimud at " + path + " within 300 ms\n");
}

// Something on the socket that is not rimud: it accepts rimuctl's connection and writes
// `lines` (the greeting and whatever follows) at once, then keeps the connection open until
// rimuctl has exited, so rimuctl's request never meets a closed socket.
CommandResult rimuctl_against_peer(const std::string& path, const std::string& lines, std::vector<std::string> args) {
  const int listener = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  if (listener < 0 || bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || listen(listener, 4) != 0) {
    throw std::system_error(errno, std::generic_category(), "listen on " + path);
  }
  int peer = -1;
  args.insert(args.begin(), {RIMUCTL_PATH, "--socket", path});
  CommandResult r = run_command(std::move(args), [&] {
    pollfd ready{listener, POLLIN, 0};
    if (poll(&ready, 1, 10000) != 1) return;  // rimuctl never connected: its output says why
    peer = accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
    if (peer >= 0 && write(peer, lines.data(), lines.size()) != static_cast<ssize_t>(lines.size())) {
      throw std::system_error(errno, std::generic_category(), "write to rimuctl");
    }
  });
  if (peer >= 0) close(peer);
  close(listener);
  unlink(path.c_str());
  return r;
}

TEST_F(Rimuctl, PeerLinesThatAreNotRimudObjectsAreAClearErrorNotAnAbort) {
  const std::string path = dir_.file("impostor.sock");
  const std::string greeting = R"({"class":"VERSION","proto_major":1})"
                               "\n";
  struct Case {
    std::string lines;
    std::string expected_err;
  };
  const std::vector<Case> cases{
      {"[1,2]\n", "rimuctl: rimud at " + path + " sent a line that is JSON but not an object: [1,2]\n"},
      {"42\n", "rimuctl: rimud at " + path + " sent a line that is JSON but not an object: 42\n"},
      {R"({"class":7})"
       "\n",
       "rimuctl: rimud at " + path + " sent an object whose 'class' is 7, not a string: {\"class\":7}\n"},
      {R"({"class":"VERSION","proto_major":"one"})"
       "\n",
       "rimuctl: " + path + " sent a VERSION object whose proto_major is \"one\", not a whole number (is it rimud?)\n"},
      {greeting + "[1,2]\n", "rimuctl: rimud at " + path + " sent a line that is JSON but not an object: [1,2]\n"},
      {greeting + R"({"class":"ERROR","message":5})"
                  "\n",
       "rimuctl: rimud at " + path +
           " sent an object whose 'message' is 5, not a string: "
           "{\"class\":\"ERROR\",\"message\":5}\n"},
  };
  for (const Case& c : cases) {
    const CommandResult r = rimuctl_against_peer(path, c.lines, {"health"});
    EXPECT_EQ(r.status, 2) << c.lines;
    EXPECT_EQ(r.err, c.expected_err) << c.lines;
    EXPECT_EQ(r.out, "") << c.lines;
  }
}

// EX_USAGE for every usage error, not CLI11's 105-114 (2 means "could not be reached").
TEST_F(Rimuctl, UsageErrorsExit64) {
  CommandResult r = run_command({RIMUCTL_PATH});
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.err.find("A subcommand is required"), std::string::npos) << r.err;
  r = run_command({RIMUCTL_PATH, "reset", "0"});
  EXPECT_EQ(r.status, 64);
  EXPECT_NE(r.err.find("must be a sensor number, from 1"), std::string::npos) << r.err;
  r = run_command({RIMUCTL_PATH, "health", "--no-such-option"});
  EXPECT_EQ(r.status, 64);
  r = run_command({RIMUCTL_PATH, "--timeout", "0", "health"});
  EXPECT_EQ(r.status, 64);
  r = run_command({RIMUCTL_PATH, "frobnicate"});
  EXPECT_EQ(r.status, 64);
  r = run_command({RIMUCTL_PATH, "--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("watch"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 watch ended because rimud closed the connection"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("64 a usage error"), std::string::npos) << r.out;
}

TEST(RimuAlign, UsageErrorsExit2) {
  CommandResult r = run_command({RIMU_ALIGN_PATH});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("log is required"), std::string::npos) << r.err;
  r = run_command({RIMU_ALIGN_PATH, "x.log", "--no-such-option"});
  EXPECT_EQ(r.status, 2);
  r = run_command({RIMU_ALIGN_PATH, "x.log", "--nodes", "seven"});
  EXPECT_EQ(r.status, 2);
  r = run_command({RIMU_ALIGN_PATH, "--help"});
  EXPECT_EQ(r.status, 0);
}

// A replay serving the socket closes it when the log ends: `watch` reports that end and exits
// 3, not 2 ("could not be reached"). The real rimud, paced at 4x (the sample log is 12 s).
TEST_F(Rimuctl, WatchOfAReplayThatEndsExits3) {
  const std::string path = dir_.file("replay.sock");
  pid_t rimud = 0;
  std::vector<std::string> args{RIMUD_PATH, "--replay", SAMPLE_LOG, "--speed", "4", "--socket", path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  ASSERT_EQ(posix_spawn(&rimud, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // The socket appears once rimud listens: wait for that event (bounded), not for a time.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  struct stat st {};
  while (::stat(path.c_str(), &st) != 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  const CommandResult r = run_command({RIMUCTL_PATH, "--socket", path, "watch"});
  EXPECT_EQ(wait_exit_status(rimud), 0);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("ended the watch after [1-9][0-9]* HEALTH objects .*replay ended")))
      << r.err;
  EXPECT_NE(r.out.find("3:FAULTY(parity_single "), std::string::npos) << r.out;
}

}  // namespace
}  // namespace rimu::daemon::testing
