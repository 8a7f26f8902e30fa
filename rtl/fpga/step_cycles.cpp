// Prints hls::step_cycles_at_most(neurons, muscles, entries) for report.py,
// so that the bitstream report uses the engine's cycle formula from its one
// source (hls/lw_host_port.cpp) instead of a copy. The exact count depends
// on how many rows are odd; this is the most a step of that size takes.
#include <cstdio>
#include <cstdlib>

#include "hls/lw_host_port.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s NEURONS MUSCLES ENTRIES\n", argv[0]);
    return 2;
  }
  const int n = std::atoi(argv[1]), m = std::atoi(argv[2]), e = std::atoi(argv[3]);
  std::printf("%u\n", lockworm::hls::step_cycles_at_most(n, m, e));
  return 0;
}
