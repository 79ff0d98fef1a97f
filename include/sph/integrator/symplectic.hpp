#pragma once
/// \file
/// The symplectic position-Verlet integrator (Leimkuhler, Reich & Skeel 1996).
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <sph/integrator/concepts.hpp>
#include <sph/io/checkpoint.hpp>
#include <vector>

namespace sph {

/// Symplectic position-Verlet (Leimkuhler, Reich & Skeel 1996), the seed paper's
/// Eqs. (20)-(21), in the form of SPHysics/DualSPHysics: half drift r^{n+1/2} = r^n + dt/2 V^n,
/// v^{n+1/2} = v^n + dt/2 F^n, rho^{n+1/2} = rho^n + dt/2 D^n; with the rates at n+1/2,
/// v^{n+1} = v^n + dt F^{n+1/2}, r^{n+1} = r^{n+1/2} + dt/2 (v^{n+1} + V^{n+1/2} - v^{n+1/2}),
/// and the density updated at the end of the step by
/// rho^{n+1} = rho^n (2 - eps)/(2 + eps), eps = -dt D^{n+1/2} / rho^{n+1/2} (Monaghan 2005).
/// Time-reversible without dissipation; two rate evaluations per step.
template <std::floating_point S, int D>
class Symplectic {
 public:
  static constexpr int evaluations_per_step = 2;     ///< Rate evaluations per step.
  static constexpr const char* name = "symplectic";  ///< Name stored in checkpoints.
  /// Nothing outlives a step: nothing moves with a particle to another process.
  static constexpr int history_values = 0;

  /// Advances sys by one step of dt = sys.time_step() (from the rates at the start of the
  /// step); returns dt.
  template <IntegrableSystem Sys>
  S step(Sys& sys) {
    sys.evaluate_rates();
    const S dt = sys.time_step();
    const auto mov = sys.moving();
    const auto evo = sys.evolving();
    resize(evo.second);
    const S half = dt / 2;
    const auto P = detail::state_pointers(sys);
    std::array<S*, D> v0;
    for (int d = 0; d < D; ++d) v0[std::size_t(d)] = v0_[std::size_t(d)].data();
    S* rho0 = rho0_.data();
    detail::parallel_for(mov, [&](std::size_t i) {
      for (std::size_t d = 0; d < std::size_t(D); ++d) {
        v0[d][i] = P.v[d][i];
        P.x[d][i] += half * P.drift[d][i];
        P.v[d][i] += half * P.a[d][i];
      }
    });
    detail::parallel_for(evo, [&](std::size_t i) {
      rho0[i] = P.rho[i];
      P.rho[i] += half * P.drho[i];
    });
    sys.evaluate_rates();
    detail::parallel_for(mov, [&](std::size_t i) {
      for (std::size_t d = 0; d < std::size_t(D); ++d) {
        const S v_half = P.v[d][i];
        const S v_new = v0[d][i] + dt * P.a[d][i];
        P.x[d][i] += half * (v_new + P.drift[d][i] - v_half);
        P.v[d][i] = v_new;
      }
    });
    detail::parallel_for(evo, [&](std::size_t i) {
      const S eps = -P.drho[i] / P.rho[i] * dt;
      P.rho[i] = rho0[i] * (2 - eps) / (2 + eps);
    });
    return dt;
  }

  /// The saved state at n is dead between steps: nothing to reorder, nothing to checkpoint
  /// but the scheme's name.
  void reorder(std::span<const std::uint32_t>) {}
  /// Writes the scheme's name.
  void save_state(StateWriter& w) const { w.text(name); }
  /// Reads the scheme's name; throws checkpoint_error if it is another scheme's.
  void load_state(StateReader& r) { r.expect_text(name, "integrator"); }

  /// Bytes held by the saved state (v^n, rho^n).
  std::size_t storage_bytes() const {
    std::size_t bytes = rho0_.capacity() * sizeof(S);
    for (const auto& c : v0_) bytes += c.capacity() * sizeof(S);
    return bytes;
  }

 private:
  void resize(std::size_t n) {
    for (auto& c : v0_) c.resize(n);
    rho0_.resize(n);
  }

  std::array<std::vector<S>, D> v0_;
  std::vector<S> rho0_;
};

}  // namespace sph
