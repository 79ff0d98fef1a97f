#pragma once
// The MARIN dam-break particle set of the distributed layer's benchmarks (bench_decomposition,
// mpi/bench_exchange): the full tank at rest, as sph-dambreak builds it from its scene file
// (examples/dambreak/marin.toml), and the neighbour grid a solver sorts it into.
#include <map>
#include <sph/sph.hpp>
#include <utility>

#include "../examples/dambreak/setup.hpp"

namespace bench_marin {

using S = float;
constexpr int D = 3;

/// A particle set and the grid it is sorted into.
struct Scene {
  sph::InitialParticles<S, D> particles;
  sph::CellGrid<S, D> grid;
};

/// The MARIN particles at dx and the grid a solver would sort them into (cell edge 2h + skin,
/// h = 1.3 dx, Courant 0.2, the domain of bench_solver and sph-dambreak). With ghost_nodes, the
/// set of `--boundary mdbc`: the walls mDBC builds (3 layers), a solid box, ghost offsets.
inline const Scene& marin(double dx_d, bool ghost_nodes = false) {
  static std::map<std::pair<double, bool>, Scene> memo;
  auto it = memo.find({dx_d, ghost_nodes});
  if (it != memo.end()) return it->second;
  static const dambreak::Scene sc = dambreak::read_scene(SPH_DAMBREAK_DIR "/marin.toml");
  const S dx = S(dx_d), h = S(1.3) * dx;
  const sph::Tait<S> eos(S(sc.rho0), S(sc.sound_speed()));
  sph::Domain<S, D> domain;
  const S margin = S(4) * h;
  domain.lo = sph::Vec<S, D>(-margin, -margin, -margin);
  domain.hi = sph::Vec<S, D>(S(sc.tank[0]) + margin, S(sc.tank[1]) + margin, S(1.6 * sc.tank[2]));
  const S reach = S(2) * h + sph::default_skin(h, S(0.2));
  const int layers = dambreak::wall_layers(sc, dx, h, ghost_nodes);
  Scene scene{dambreak::scene_particles(sc, dx, eos, layers, S(0), ghost_nodes),
              sph::CellGrid<S, D>(domain, reach)};
  return memo.emplace(std::pair(dx_d, ghost_nodes), std::move(scene)).first->second;
}

}  // namespace bench_marin
