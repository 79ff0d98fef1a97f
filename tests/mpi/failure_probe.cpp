// A program for failure_modes.py: how a multi-rank job ends when a rank fails.
//   failure_probe throw     the last rank throws while the others wait in a collective call
//   failure_probe refuse    every rank checks an input that is bad on one rank
//   (Communicator::agree) failure_probe pass      nothing fails
#include <mpi.h>

#include <cstdio>
#include <sph/core/error.hpp>
#include <sph/distributed/mpi.hpp>
#include <stdexcept>
#include <string>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  const std::string mode = argc > 1 ? argv[1] : "pass";
  int status = 0;
  {
    const sph::distributed::Communicator comm;
    status = sph::distributed::run_guarded(comm, [&](const sph::distributed::Communicator& c) {
      const int last = c.size() - 1;
      if (mode == "throw") {
        if (c.rank() == last) throw std::runtime_error("density out of band at particle 17");
        MPI_Barrier(c.get());  // the others wait here for the rank that is gone
      } else if (mode == "refuse") {
        c.agree([&] { sph::require(c.rank() != last, "--dx", 0.5, "must be in [0.005, 0.1]"); });
      }
      if (c.rank() == 0) std::printf("probe finished\n");
      return 0;
    });
  }
  MPI_Finalize();
  return status;
}
