// The rimu-mc executable as a shell runs it: exit status, and stdout kept apart from stderr.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace {

struct BinaryOutcome {
  int status = -1;
  std::string out;
  std::string err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

BinaryOutcome run_binary(const std::vector<std::string>& args) {
  const std::string dir = ::testing::TempDir();
  const std::string out_path = dir + "/rimu-mc-" + std::to_string(::getpid()) + ".out";
  const std::string err_path = dir + "/rimu-mc-" + std::to_string(::getpid()) + ".err";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<std::string> argv_storage{RIMU_MC_BINARY};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_storage.size() + 1);
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  BinaryOutcome r;
  if (posix_spawn(&pid, RIMU_MC_BINARY, &actions, nullptr, argv.data(), environ) == 0) {
    int wstatus = 0;
    ::waitpid(pid, &wstatus, 0);
    r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  }
  posix_spawn_file_actions_destroy(&actions);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  return r;
}

TEST(RimuMcBinary, RunsTheMainJobsTable) {
  const BinaryOutcome r = run_binary({"table2", "--paper", "--trials", "500"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Table 2"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(RimuMcBinary, ThreadCountDoesNotChangeTheCsv) {
  const BinaryOutcome one = run_binary({"table3", "--paper", "--trials", "1200", "--csv", "--threads", "1"});
  const BinaryOutcome two = run_binary({"table3", "--paper", "--trials", "1200", "--csv", "--threads", "2"});
  EXPECT_EQ(one.status, 0);
  EXPECT_EQ(one.out, two.out);
  EXPECT_FALSE(one.out.empty());
}

TEST(RimuMcBinary, BadArgumentsExitTwoWithAMessageAndNothingOnStdout) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases{
      {{"frobnicate"}, "unknown command 'frobnicate'"}, {{"table2", "--no-such-option"}, "--no-such-option"},
      {{"sweep", "--pair", "1+2"}, "--pair '1+2'"},     {{"sweep", "--pair", "1-2", "--fn", "3:"}, "--fn '3:'"},
      {{"table3", "--pfa", "1.5"}, "--pfa '1.5'"},
  };
  for (const Case& c : cases) {
    const BinaryOutcome r = run_binary(c.args);
    EXPECT_EQ(r.status, 2) << c.message;
    EXPECT_TRUE(r.out.empty()) << c.message << ": " << r.out;
    EXPECT_EQ(r.err.rfind("rimu-mc: error: ", 0), 0U) << r.err;
    EXPECT_NE(r.err.substr(0, r.err.find('\n')).find(c.message), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("usage: rimu-mc"), std::string::npos) << r.err;
  }
}

}  // namespace
