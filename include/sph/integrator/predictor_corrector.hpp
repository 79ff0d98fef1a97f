#pragma once
/// \file
/// The predictor-corrector integrator of Monaghan (1989).
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <sph/integrator/concepts.hpp>
#include <sph/io/checkpoint.hpp>
#include <vector>

namespace sph {

/// Predictor-corrector (Monaghan 1989), the seed paper's Eqs. (15)-(17): predict to
/// n+1/2 with the rates at n, correct the half step with the rates at n+1/2, then
/// q^{n+1} = 2 q^{n+1/2} - q^n. Second order; two rate evaluations per step.
template <std::floating_point S, int D>
class PredictorCorrector {
 public:
  static constexpr int evaluations_per_step = 2;              ///< Rate evaluations per step.
  static constexpr const char* name = "predictor-corrector";  ///< Name stored in checkpoints.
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
    std::array<S*, D> x0, v0;
    for (int d = 0; d < D; ++d) {
      x0[std::size_t(d)] = x0_[std::size_t(d)].data();
      v0[std::size_t(d)] = v0_[std::size_t(d)].data();
    }
    S* rho0 = rho0_.data();
    detail::parallel_for(mov, [&](std::size_t i) {
      for (std::size_t d = 0; d < std::size_t(D); ++d) {
        x0[d][i] = P.x[d][i];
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
        P.x[d][i] = x0[d][i] + dt * P.drift[d][i];
        P.v[d][i] = v0[d][i] + dt * P.a[d][i];
      }
    });
    detail::parallel_for(evo, [&](std::size_t i) { P.rho[i] = rho0[i] + dt * P.drho[i]; });
    return dt;
  }

  /// The saved state at n is dead between steps: nothing to reorder, nothing to checkpoint
  /// but the scheme's name.
  void reorder(std::span<const std::uint32_t>) {}
  /// Writes the scheme's name.
  void save_state(StateWriter& w) const { w.text(name); }
  /// Reads the scheme's name; throws checkpoint_error if it is another scheme's.
  void load_state(StateReader& r) { r.expect_text(name, "integrator"); }

  /// Bytes held by the saved state (x^n, v^n, rho^n).
  std::size_t storage_bytes() const {
    std::size_t bytes = rho0_.capacity() * sizeof(S);
    for (const auto& c : x0_) bytes += c.capacity() * sizeof(S);
    for (const auto& c : v0_) bytes += c.capacity() * sizeof(S);
    return bytes;
  }

 private:
  void resize(std::size_t n) {
    for (auto& c : x0_) c.resize(n);
    for (auto& c : v0_) c.resize(n);
    rho0_.resize(n);
  }

  std::array<std::vector<S>, D> x0_, v0_;
  std::vector<S> rho0_;
};

}  // namespace sph
