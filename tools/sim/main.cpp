#include <iostream>

#include "tools/sim/command_line.hpp"

int main(int argc, char** argv) {
  // The log may go to standard output: C++ streams alone are much faster there.
  std::ios::sync_with_stdio(false);
  return rimu::sim::run_rimu_sim(argc, argv, std::cout, std::cerr);
}
