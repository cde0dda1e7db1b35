// A replay from a FIFO answers its health socket however the FIFO fills (issue 17, item 7):
// the real rimud replaying at --speed max from a FIFO that a writer fills in bursts with
// silences between them, while a client asks ?HEALTH; every ten times a second. Before,
// the replay read its input on the loop that serves the socket, in whole 64 KiB buffers:
// while the pipe held less, nothing was answered (the 12-hour soak saw 48 of 86
// `rimuctl health` unanswered within 10 s). Now the log is read on a thread of its own, and
// the socket is served before a FIFO's writer comes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/daemon/rimud_process.hpp"
#include "tests/server/server_test_support.hpp"

namespace rimu::robustness {
namespace {

using namespace std::chrono_literals;
using Client = daemon::testing::LineClient;

constexpr int kBursts = 4;
// Longer than the answer bound: a loop blocked on the empty pipe shows as a late answer.
constexpr auto kSilence = 3s;
// Generous for a loaded two-core machine; a loop that waits for the pipe waits seconds.
constexpr auto kAnswerBound = 1500ms;

std::vector<std::string> sample_lines() {
  std::vector<std::string> lines;
  std::string text = test::read_file(RIMUD_SAMPLE_LOG);
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    lines.push_back(text.substr(at, end - at + 1));
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return lines;
}

// The socket file exists from bind(); connecting succeeds from listen(), a moment later.
std::optional<Client> connect_when_listening(const std::string& socket) {
  std::optional<Client> client;
  test::wait_until([&] {
    try {
      client.emplace(Client::connect_unix(socket));
      return true;
    } catch (const std::exception&) {
      return false;
    }
  });
  return client;
}

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

TEST(FifoReplay, EveryHealthQueryIsAnsweredWhileTheFifoFillsInBurstsAndSilences) {
  const std::string dir = test::make_temp_dir("rimud-fifo-replay");
  const std::string fifo = dir + "/log.fifo";
  const std::string socket = dir + "/rimud.sock";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  test::RunningProcess rimud({RIMUD_BINARY, "--replay", fifo, "--speed", "max", "--socket", socket});
  // Opening for writing waits for rimud to open the reading end.
  const int writer = ::open(fifo.c_str(), O_WRONLY | O_CLOEXEC);
  ASSERT_GE(writer, 0);

  const std::vector<std::string> lines = sample_lines();
  ASSERT_GT(lines.size(), 1000U);
  std::atomic<bool> fed{false};
  std::atomic<bool> write_failed{false};
  // Joined however the test ends (an ASSERT returns early), before the writer is closed.
  std::jthread feeder([&] {
    const std::size_t per_burst = (lines.size() + kBursts - 1) / kBursts;
    for (std::size_t first = 0; first < lines.size(); first += per_burst) {
      std::string burst;
      for (std::size_t i = first; i < std::min(lines.size(), first + per_burst); ++i) burst += lines[i];
      if (!write_all(writer, burst)) write_failed = true;
      std::this_thread::sleep_for(kSilence);  // the writer stays, silent: no end of stream
    }
    fed = true;
  });

  std::optional<Client> connected = connect_when_listening(socket);
  ASSERT_TRUE(connected.has_value()) << rimud.err();
  Client& client = *connected;
  const std::optional<std::string> greeting = client.read_line(30s);
  ASSERT_TRUE(greeting.has_value()) << "no VERSION within 30 s";
  EXPECT_EQ(nlohmann::json::parse(*greeting).value("class", ""), "VERSION");
  int asked = 0;
  std::vector<std::chrono::milliseconds> late;
  while (!fed) {
    const auto sent = std::chrono::steady_clock::now();
    client.send("?HEALTH;\n");
    const std::optional<std::string> reply = client.read_line(30s);
    const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - sent);
    ++asked;
    ASSERT_TRUE(reply.has_value()) << "no reply within 30 s";
    EXPECT_EQ(nlohmann::json::parse(*reply).value("class", ""), "HEALTH") << *reply;
    if (took > kAnswerBound) late.push_back(took);
    std::this_thread::sleep_for(100ms);  // the query rate, not a wait for an event
  }
  feeder.join();
  ::close(writer);  // the end of the log

  EXPECT_FALSE(write_failed);
  EXPECT_GE(asked, kBursts * 20);  // the silences alone are 12 s at 10 queries a second
  EXPECT_TRUE(late.empty()) << late.size() << " of " << asked << " queries answered after more than "
                            << kAnswerBound.count() << " ms, the first after " << late.front().count() << " ms";
  ASSERT_EQ(rimud.wait(30'000), 0) << rimud.err();
  const std::size_t frames = static_cast<std::size_t>(
      std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return !l.empty() && l.front() == '('; }));
  EXPECT_NE(rimud.err().find(std::to_string(lines.size()) + " lines, " + std::to_string(frames) + " frames"),
            std::string::npos)
      << rimud.err();
}

// The reading thread waits for a writer that never comes (a recorder not started yet):
// meanwhile the socket answers, and SIGTERM ends the replay at once, as for a file.
TEST(FifoReplay, TheSocketAnswersBeforeTheFifoHasAWriterAndSigtermEndsTheWait) {
  const std::string dir = test::make_temp_dir("rimud-fifo-wait");
  const std::string fifo = dir + "/log.fifo";
  const std::string socket = dir + "/rimud.sock";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  test::RunningProcess rimud({RIMUD_BINARY, "--replay", fifo, "--speed", "max", "--socket", socket});
  std::optional<Client> connected = connect_when_listening(socket);
  ASSERT_TRUE(connected.has_value()) << rimud.err();
  Client& client = *connected;
  const std::optional<std::string> greeting = client.read_line(10s);
  ASSERT_TRUE(greeting.has_value()) << rimud.err();
  client.send("?HEALTH;\n");
  const std::optional<std::string> reply = client.read_line(10s);
  ASSERT_TRUE(reply.has_value()) << rimud.err();
  EXPECT_EQ(nlohmann::json::parse(*reply).value("class", ""), "HEALTH") << *reply;
  rimud.signal(SIGTERM);
  EXPECT_EQ(rimud.wait(10'000), 0) << rimud.err();
  EXPECT_NE(rimud.err().find(": 0 lines, 0 frames"), std::string::npos) << rimud.err();
}

}  // namespace
}  // namespace rimu::robustness
