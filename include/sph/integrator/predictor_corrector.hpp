#pragma once
/// Predictor-corrector (Monaghan 1989), the seed paper's Eqs. (15)-(17): predict to
/// n+1/2 with the rates at n, correct the half step with the rates at n+1/2, then
/// q^{n+1} = 2 q^{n+1/2} - q^n. Second order; two rate evaluations per step.
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <vector>

#include <sph/integrator/concepts.hpp>

namespace sph {

template <std::floating_point S, int D>
class PredictorCorrector {
 public:
  static constexpr int evaluations_per_step = 2;
  static constexpr const char* name = "predictor-corrector";

  template <IntegrableSystem Sys>
  S step(Sys& sys) {
    sys.evaluate_rates();
    const S dt = sys.time_step();
    const auto mov = sys.moving();
    const auto evo = sys.evolving();
    resize(evo.second);
    const S half = dt / 2;
    for (int d = 0; d < D; ++d) {
      S *x = sys.x(d), *v = sys.v(d), *a = sys.a(d), *V = sys.drift(d);
      S *x0 = x0_[d].data(), *v0 = v0_[d].data();
      detail::parallel_for(mov, [=](std::size_t i) {
        x0[i] = x[i];
        v0[i] = v[i];
        x[i] = x[i] + half * V[i];
        v[i] = v[i] + half * a[i];
      });
    }
    {
      S *rho = sys.rho(), *drho = sys.drho(), *rho0 = rho0_.data();
      detail::parallel_for(evo, [=](std::size_t i) {
        rho0[i] = rho[i];
        rho[i] = rho[i] + half * drho[i];
      });
    }
    sys.evaluate_rates();
    for (int d = 0; d < D; ++d) {
      S *x = sys.x(d), *v = sys.v(d), *a = sys.a(d), *V = sys.drift(d);
      const S *x0 = x0_[d].data(), *v0 = v0_[d].data();
      detail::parallel_for(mov, [=](std::size_t i) {
        x[i] = x0[i] + dt * V[i];
        v[i] = v0[i] + dt * a[i];
      });
    }
    {
      S *rho = sys.rho(), *drho = sys.drho();
      const S* rho0 = rho0_.data();
      detail::parallel_for(evo, [=](std::size_t i) { rho[i] = rho0[i] + dt * drho[i]; });
    }
    return dt;
  }

  /// The saved state at n is dead between steps: nothing to reorder.
  void reorder(std::span<const std::uint32_t>) {}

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
