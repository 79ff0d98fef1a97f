#pragma once
// The scene of the multi-rank solver tests: the same on every rank (a fixed seed).
#include <random>
#include <sph/sph.hpp>

#include "../solver_test_support.hpp"

namespace sph_mpi_test {

using sph_test::Vec;

/// A tank with two wall layers on five sides and water in its left half, perturbed: positions
/// by up to 0.15 dx, random velocities and densities, so that every term of the rates is
/// non-zero and no two pairs are alike; drift [m/s] is added to every fluid velocity along x.
template <class S>
sph::InitialParticles<S, 3> perturbed_tank(const sph_test::Numbers<S>& n, const Vec<S, 3>& hi,
                                           double drift = 0) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  sph::InitialParticles<S, 3> init;
  const double dx = double(n.dx);
  const int nx = int(double(hi[0]) / dx), ny = int(double(hi[1]) / dx),
            nz = int(double(hi[2]) / dx);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec<S, 3> p(S((i + 0.5) * dx), S((j + 0.5) * dx), S((k + 0.5) * dx));
        const bool wall = i < 2 || i >= nx - 2 || j < 2 || j >= ny - 2 || k < 2;
        if (wall) {
          init.boundary.push_back(p);
          init.boundary_density.push_back(S(sph_test::rho0 * (1.005 + 0.005 * u(rng))));
        } else if (i < nx / 2 && k < nz - 3) {
          Vec<S, 3> q = p;
          for (int d = 0; d < 3; ++d) q[d] += S(0.15 * dx * u(rng));
          init.fluid.push_back(q);
          init.fluid_velocity.push_back(
              Vec<S, 3>(S(drift + 0.3 * u(rng)), S(0.3 * u(rng)), S(0.3 * u(rng))));
          init.fluid_density.push_back(S(sph_test::rho0 * (1 + 0.005 * u(rng))));
        }
      }
    }
  }
  return init;
}

}  // namespace sph_mpi_test
