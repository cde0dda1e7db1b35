// The corpus replay: runs a fuzz target's LLVMFuzzerTestOneInput over files (or every file
// in directories) given on the command line, once each, without libFuzzer. This is how the
// committed corpus and the regression inputs run in the g++ release and sanitizer builds;
// an invariant that breaks aborts, and the CTest fails.

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// An input that hangs (an endless loop in the code under test) is named and fails at once,
// rather than costing the whole CTest timeout without saying which input it was.
constexpr unsigned kSecondsPerInput = 10;
char current_input[4096] = "";

extern "C" void on_alarm(int) {
  static constexpr char kPrefix[] = "replay: still running after 10 s (a hang?): ";
  (void)!::write(STDERR_FILENO, kPrefix, sizeof kPrefix - 1);
  (void)!::write(STDERR_FILENO, current_input, std::strlen(current_input));
  (void)!::write(STDERR_FILENO, "\n", 1);
  ::_exit(3);
}

int run_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // A copy of exactly `size` bytes, so ASan sees a read past the end as one.
  const std::vector<std::uint8_t> input(bytes.begin(), bytes.end());
  std::snprintf(current_input, sizeof current_input, "%s", path.c_str());
  ::alarm(kSecondsPerInput);
  LLVMFuzzerTestOneInput(input.data(), input.size());
  ::alarm(0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
    return 2;
  }
  std::signal(SIGALRM, on_alarm);
  std::size_t inputs = 0;
  int failures = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path arg(argv[i]);
    std::error_code ec;
    if (std::filesystem::is_directory(arg, ec)) {
      std::vector<std::filesystem::path> files;
      for (const auto& entry : std::filesystem::directory_iterator(arg)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        failures += run_file(f);
        ++inputs;
      }
    } else {
      failures += run_file(arg);
      ++inputs;
    }
  }
  if (inputs == 0) {
    std::fprintf(stderr, "replay: no inputs found\n");
    return 1;
  }
  std::printf("replay: %zu inputs\n", inputs);
  return failures == 0 ? 0 : 1;
}
