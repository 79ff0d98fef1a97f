#pragma once
/// \file
/// The IntegrableSystem, Integrator and CheckpointableIntegrator concepts.
///
/// Time integrators advance a system of particles d v/dt = F, d rho/dt = D, d r/dt = V (the
/// seed paper's Eq. 14). They see the system only through IntegrableSystem, so the same
/// integrator advances an SPH particle set or a test ODE.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <sph/core/parallel.hpp>
#include <utility>
#include <vector>

namespace sph {

class StateWriter;
class StateReader;

/// What an integrator needs from the system it advances:
/// - moving(): [begin, end) of the particles whose position and velocity evolve;
/// - evolving(): [begin, end) of the particles whose density evolves (a superset: dynamic
///   boundary particles evolve density but do not move);
/// - x(d), v(d), a(d), drift(d): component d of position, velocity, acceleration F and the
///   velocity that moves the particle V (v itself, or v corrected by XSPH), as pointers;
/// - rho(), drho(): density and its rate D;
/// - evaluate_rates(): F, D and V at the current state; time_step(): the stable dt from the
///   last evaluation (Monaghan & Kos 1999 for SPH, a constant for a test ODE).
template <class Sys>
concept IntegrableSystem = requires(Sys& sys, int d) {
  typename Sys::scalar_type;
  { Sys::dimension } -> std::convertible_to<int>;
  { sys.moving() } -> std::same_as<std::pair<std::size_t, std::size_t>>;
  { sys.evolving() } -> std::same_as<std::pair<std::size_t, std::size_t>>;
  { sys.x(d) } -> std::same_as<typename Sys::scalar_type*>;
  { sys.v(d) } -> std::same_as<typename Sys::scalar_type*>;
  { sys.a(d) } -> std::same_as<typename Sys::scalar_type*>;
  { sys.drift(d) } -> std::same_as<typename Sys::scalar_type*>;
  { sys.rho() } -> std::same_as<typename Sys::scalar_type*>;
  { sys.drho() } -> std::same_as<typename Sys::scalar_type*>;
  sys.evaluate_rates();
  { sys.time_step() } -> std::same_as<typename Sys::scalar_type>;
};

/// A time integrator: step(sys) advances sys by one step and returns the dt it used;
/// reorder(order) permutes any per-particle history it keeps when the system reorders its
/// particles (new index k holds old particle order[k]); storage_bytes() is that history's size.
template <class I, class Sys>
concept Integrator = IntegrableSystem<Sys> &&
    requires(I& integrator, const I& cintegrator, Sys& sys, std::span<const std::uint32_t> order) {
  { integrator.step(sys) } -> std::same_as<typename Sys::scalar_type>;
  integrator.reorder(order);
  { cintegrator.storage_bytes() } -> std::convertible_to<std::size_t>;
  { I::evaluations_per_step } -> std::convertible_to<int>;
};

/// An integrator whose history between steps can be checkpointed: save_state writes what it
/// keeps from one step to the next, load_state reads it back. The solver requires it only
/// when a checkpoint is written or read.
template <class I>
concept CheckpointableIntegrator = requires(const I& ci, I& i, StateWriter& w, StateReader& r) {
  ci.save_state(w);
  i.load_state(r);
};

/// An integrator whose per-particle history between steps can move with its particle to
/// another process (a distributed run, sph::distributed::MpiPartition): history_values numbers
/// per particle, 0 when nothing outlives a step. Otherwise history_size() is the number of
/// particles the history holds (0 before the first step), history(i, out) copies particle i's
/// history_values numbers into out, resize_history(n) sizes it for n particles and
/// set_history(i, in) sets particle i's.
template <class I, class S>
concept MigratableIntegrator = requires {
  { I::history_values } -> std::convertible_to<int>;
}
&&(I::history_values == 0 || requires(I & i, const I& ci, std::size_t k, S* out, const S* in) {
  { ci.history_size() } -> std::convertible_to<std::size_t>;
  ci.history(k, out);
  i.resize_history(k);
  i.set_history(k, in);
});

namespace detail {

/// The interface of an IntegrableSystem in D dimensions with scalar S and nothing behind it:
/// what a solver checks its integrator against before the solver type itself is complete.
template <std::floating_point S, int D>
struct IntegrableArchetype {
  using scalar_type = S;
  static constexpr int dimension = D;
  std::pair<std::size_t, std::size_t> moving() const;
  std::pair<std::size_t, std::size_t> evolving() const;
  S* x(int d);
  S* v(int d);
  S* a(int d);
  S* drift(int d);
  S* rho();
  S* drho();
  void evaluate_rates();
  S time_step() const;
};

/// The state arrays of an IntegrableSystem as pointers, fetched once per stage.
template <class Sys>
struct StatePointers {
  using S = typename Sys::scalar_type;
  std::array<S*, Sys::dimension> x, v, a, drift;
  S* rho;
  S* drho;
};

template <class Sys>
StatePointers<Sys> state_pointers(Sys& sys) {
  StatePointers<Sys> p{};
  for (int d = 0; d < Sys::dimension; ++d) {
    p.x[std::size_t(d)] = sys.x(d);
    p.v[std::size_t(d)] = sys.v(d);
    p.a[std::size_t(d)] = sys.a(d);
    p.drift[std::size_t(d)] = sys.drift(d);
  }
  p.rho = sys.rho();
  p.drho = sys.drho();
  return p;
}

}  // namespace detail
}  // namespace sph
