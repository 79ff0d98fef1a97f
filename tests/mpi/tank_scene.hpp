#pragma once
// The scene of the multi-rank solver tests, the same on every rank (a fixed seed), and the
// compositions they run on it.
#include <random>
#include <sph/distributed/partition.hpp>
#include <sph/sph.hpp>

#include "../solver_test_support.hpp"

namespace sph_mpi_test {

using sph_test::Vec;

/// The lattice cells [lo, hi) of the solid box that perturbed_tank stands in its water when
/// asked: 8 cm wide and long, 10 cm high, on the floor of a tank of `layers` wall layers.
struct ObstacleCells {
  int lo[3], hi[3];
  bool holds(int i, int j, int k) const {
    return i >= lo[0] && i < hi[0] && j >= lo[1] && j < hi[1] && k >= lo[2] && k < hi[2];
  }
};
inline ObstacleCells obstacle_cells(int layers) { return {{12, 4, layers}, {16, 8, layers + 5}}; }

/// What perturbed_tank builds beside its walls and water.
struct TankShape {
  double drift = 0;          ///< added to every fluid velocity along x [m/s]
  bool side_walls = true;    ///< without, the water spans the whole width (a period)
  int layers = 2;            ///< wall layers
  bool obstacle = false;     ///< the solid box of obstacle_cells(layers) in the water
  bool full_length = false;  ///< water along the whole tank, not its left half only
};

/// A tank with shape.layers wall layers on five sides and water in its left half (or along its
/// length), perturbed: positions by up to 0.15 dx, random velocities and densities, so that
/// every term of the rates is non-zero and no two pairs are alike.
template <class S>
sph::InitialParticles<S, 3> perturbed_tank(const sph_test::Numbers<S>& n, const Vec<S, 3>& hi,
                                           const TankShape& shape = {}) {
  const int layers = shape.layers;
  const ObstacleCells box = obstacle_cells(layers);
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
        const bool side = shape.side_walls && (j < layers || j >= ny - layers);
        const bool wall = i < layers || i >= nx - layers || side || k < layers ||
                          (shape.obstacle && box.holds(i, j, k));
        if (wall) {
          init.boundary.push_back(p);
          init.boundary_density.push_back(S(sph_test::rho0 * (1.005 + 0.005 * u(rng))));
        } else if ((shape.full_length || i < nx / 2) && k < nz - 3) {
          Vec<S, 3> q = p;
          for (int d = 0; d < 3; ++d) q[d] += S(0.15 * dx * u(rng));
          init.fluid.push_back(q);
          init.fluid_velocity.push_back(
              Vec<S, 3>(S(shape.drift + 0.3 * u(rng)), S(0.3 * u(rng)), S(0.3 * u(rng))));
          init.fluid_density.push_back(S(sph_test::rho0 * (1 + 0.005 * u(rng))));
        }
      }
    }
  }
  return init;
}

/// The ghost offsets of mDBC for the walls of perturbed_tank(n, hi, shape), in init.boundary's
/// order: each wall particle's mirror image across the wall surface, each obstacle particle's
/// across the obstacle's nearest face.
template <class S>
std::vector<Vec<S, 3>> tank_ghost_offsets(const sph::InitialParticles<S, 3>& init,
                                          const sph_test::Numbers<S>& n, const Vec<S, 3>& hi,
                                          const TankShape& shape) {
  const int layers = shape.layers;
  const bool side_walls = shape.side_walls, obstacle = shape.obstacle;
  const double dx = double(n.dx), far = 1e3;
  const int nx = int(double(hi[0]) / dx), ny = int(double(hi[1]) / dx);
  sph::Box<S, 3> inside, solid;
  inside.lo = Vec<S, 3>(S(layers * dx), side_walls ? S(layers * dx) : S(-far), S(layers * dx));
  inside.hi = Vec<S, 3>(S((nx - layers) * dx), side_walls ? S((ny - layers) * dx) : S(far), S(far));
  const ObstacleCells box = obstacle_cells(layers);
  for (int d = 0; d < 3; ++d) {
    solid.lo[d] = S(box.lo[d] * dx);
    solid.hi[d] = S(box.hi[d] * dx);
  }
  std::vector<Vec<S, 3>> out;
  for (const auto& p : init.boundary) {
    const bool in_solid =
        obstacle && (p.array() > solid.lo.array()).all() && (p.array() < solid.hi.array()).all();
    out.push_back(in_solid ? sph::ghost_offsets_outside(solid, {p}, true)[0]
                           : sph::ghost_offsets_inside(inside, {p})[0]);
  }
  return out;
}

/// A solver type over the whole set, and the same composition as one rank's share.
template <class S, class Visc, class Dens, class Integ, class Transport,
          class Shifting = sph::NoShifting, class Boundary = sph::DynamicBoundary<S>>
struct Pair {
  using Whole = sph::Solver<S, 3, sph::WendlandC2<S, 3>, sph::Tait<S>, Visc, Dens, Integ, Boundary,
                            Transport, Shifting>;
  using Share =
      sph::Solver<S, 3, sph::WendlandC2<S, 3>, sph::Tait<S>, Visc, Dens, Integ, Boundary, Transport,
                  Shifting, sph::NoTensileCorrection, sph::distributed::MpiPartition<S, 3>>;
};

/// The tests' resolution: dx = 2 cm, h = 1.3 dx.
template <class S>
sph_test::Numbers<S> coarse() {
  sph_test::Numbers<S> n;
  n.dx = S(0.02);
  n.h = S(1.3) * n.dx;
  return n;
}

/// The tank of the tests: 0.6 x 0.24 x 0.36 m.
template <class S>
Vec<S, 3> tank_size() {
  return Vec<S, 3>(S(0.6), S(0.24), S(0.36));
}

/// The solver parameters of the tests' tank at resolution n.
template <class S>
sph::SolverParameters<S, 3> tank_parameters(const sph_test::Numbers<S>& n) {
  auto p = sph_test::parameters<S, 3>(n, S(0), S(1), S(9.81));
  p.domain.hi = tank_size<S>();
  return p;
}

/// The tests' delta-SPH (delta = 0.1).
template <class S>
sph::DeltaSph<S> delta_sph(const sph_test::Numbers<S>& n) {
  return sph::DeltaSph<S>(
      {.delta = S(0.1), .h = n.h, .c0 = n.c0, .rho0 = S(sph_test::rho0), .g = S(9.81)});
}

/// float, symplectic, artificial viscosity, delta-SPH, XSPH: the composition of two cases.
using FloatDeltaXsph = Pair<float, sph::ArtificialViscosity<float>, sph::DeltaSph<float>,
                            sph::Symplectic<float, 3>, sph::Xsph<float>>;
inline FloatDeltaXsph::Whole::ComponentsType float_symplectic_delta_xsph(
    const sph_test::Numbers<float>& n) {
  using S = float;
  return {sph::WendlandC2<S, 3>(n.h), sph::Tait<S>(S(sph_test::rho0), n.c0),
          sph_test::artificial(n),    delta_sph(n),
          sph::Symplectic<S, 3>(),    sph::DynamicBoundary<S>(S(sph_test::rho0)),
          sph::Xsph<S>(S(0.5))};
}

/// double, predictor-corrector, laminar + SPS, MLS every 10 steps.
using DoublePcSpsMls = Pair<double, sph::LaminarSpsViscosity<double>, sph::MlsFilter,
                            sph::PredictorCorrector<double, 3>, sph::NoXsph>;
inline DoublePcSpsMls::Whole::ComponentsType double_pc_sps_mls(const sph_test::Numbers<double>& n) {
  using S = double;
  return {sph::WendlandC2<S, 3>(n.h),
          sph::Tait<S>(S(sph_test::rho0), n.c0),
          sph::LaminarSpsViscosity<S>({.nu0 = 1e-6, .h = n.h, .dl = n.dx}),
          sph::MlsFilter(10),
          sph::PredictorCorrector<S, 3>(),
          sph::DynamicBoundary<S>(S(sph_test::rho0)),
          sph::NoXsph{}};
}

/// double, Verlet (the first-order step every 40), artificial viscosity, delta-SPH.
using DoubleVerletDelta = Pair<double, sph::ArtificialViscosity<double>, sph::DeltaSph<double>,
                               sph::Verlet<double, 3>, sph::NoXsph>;
inline DoubleVerletDelta::Whole::ComponentsType double_verlet_delta(
    const sph_test::Numbers<double>& n) {
  using S = double;
  return {sph::WendlandC2<S, 3>(n.h),
          sph::Tait<S>(S(sph_test::rho0), n.c0),
          sph_test::artificial(n),
          delta_sph(n),
          sph::Verlet<S, 3>(),
          sph::DynamicBoundary<S>(S(sph_test::rho0)),
          sph::NoXsph{}};
}

/// float, symplectic, delta-SPH, Fickian shifting, mDBC: case 13's composition, with the tests'
/// artificial viscosity.
using FloatMdbcShifting =
    Pair<float, sph::ArtificialViscosity<float>, sph::DeltaSph<float>, sph::Symplectic<float, 3>,
         sph::NoXsph, sph::FickianShifting<float, 3>, sph::ModifiedDynamicBoundary<float, 3>>;
inline FloatMdbcShifting::Whole::ComponentsType float_mdbc_shifting(
    const sph_test::Numbers<float>& n) {
  using S = float;
  return {sph::WendlandC2<S, 3>(n.h),
          sph::Tait<S>(S(sph_test::rho0), n.c0),
          sph_test::artificial(n),
          delta_sph(n),
          sph::Symplectic<S, 3>(),
          sph::ModifiedDynamicBoundary<S, 3>({.rho0 = S(sph_test::rho0)}),
          sph::NoXsph{},
          sph::FickianShifting<S, 3>({.h = n.h})};
}

}  // namespace sph_mpi_test
