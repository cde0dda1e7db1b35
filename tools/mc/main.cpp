#include <iostream>
#include <string>
#include <vector>

#include "tools/mc/command_line.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv, argv + argc);
  return rimu::mc::run_command_line(args, std::cout, std::cerr);
}
