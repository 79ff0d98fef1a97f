/// Writes the seed corpus of the checkpoint fuzz targets: states of the small solver
/// (small_solver.hpp) at t = 0, after 4 steps and after a fluid particle was removed, as
/// payloads (for fuzz_checkpoint_state) and as checkpoint files written by
/// write_checkpoint_file (for fuzz_checkpoint_file).
/// Usage: make_seeds STATE_DIR FILE_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sph/io/checkpoint.hpp>
#include <string>

#include "small_solver.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_seeds STATE_DIR FILE_DIR\n";
    return 2;
  }
  const std::filesystem::path state_dir = argv[1], file_dir = argv[2];
  std::filesystem::create_directories(state_dir);
  std::filesystem::create_directories(file_dir);
  auto write = [&](const sph_fuzz::SmallSolver& s, const std::string& name) {
    sph::StateWriter w;
    s.save_state(w);
    std::ofstream(state_dir / (name + ".state"), std::ios::binary) << w.bytes();
    sph::write_checkpoint_file(file_dir / (name + ".sphc"), w.bytes());
  };
  auto s = sph_fuzz::make_small_solver();
  write(s, "t0");
  for (int k = 0; k < 4; ++k) {
    if (s.step()) {
      std::cerr << "make_seeds: the small solver became unstable\n";
      return 1;
    }
  }
  write(s, "steps4");
  // A density far outside the band: the monitor removes that particle within a few steps.
  s.rho()[s.boundary_count() + 2] = sph_fuzz::S(5000);
  for (int k = 0; k < 20 && s.exclusions().empty(); ++k) {
    if (s.step()) break;
  }
  if (s.failure() || s.exclusions().empty()) {
    std::cerr << "make_seeds: no fluid particle was removed\n";
    return 1;
  }
  write(s, "removed1");
  return 0;
}
