#pragma once
/// \file
/// The Verlet integrator (Verlet 1967) as in SPHysics.
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <sph/core/error.hpp>
#include <sph/integrator/concepts.hpp>
#include <sph/io/checkpoint.hpp>
#include <string>
#include <vector>

namespace sph {

/// Verlet scheme (Verlet 1967) as in SPHysics, the seed paper's Eqs. (18)-(19):
/// v^{n+1} = v^{n-1} + 2 dt F^n, rho^{n+1} = rho^{n-1} + 2 dt D^n,
/// r^{n+1} = r^n + dt V^n + dt^2 F^n / 2; every M steps (and on the first) the first-order
/// step v^{n+1} = v^n + dt F^n, rho^{n+1} = rho^n + dt D^n re-couples the two leapfrog chains.
/// One rate evaluation per step; keeps v^{n-1} and rho^{n-1}.
template <std::floating_point S, int D>
class Verlet {
 public:
  static constexpr int evaluations_per_step = 1;  ///< Rate evaluations per step.
  static constexpr const char* name = "verlet";   ///< Name stored in checkpoints.
  /// Per particle, v^{n-1} and rho^{n-1}: what moves with a particle to another process.
  static constexpr int history_values = D + 1;

  /// M = 40.
  Verlet() = default;

  /// every_m: period of the first-order step (M = 40 in SPHysics and the seed paper).
  explicit Verlet(int every_m) : every_m_(every_m) {
    detail::require(every_m >= 1, "verlet every_m", every_m, "must be >= 1");
  }

  /// M, the period of the first-order step.
  int every_m() const { return every_m_; }

  /// Advances sys by one step of dt = sys.time_step(); returns dt.
  template <IntegrableSystem Sys>
  S step(Sys& sys) {
    sys.evaluate_rates();
    const S dt = sys.time_step();
    const auto mov = sys.moving();
    const auto evo = sys.evolving();
    const bool first_order = !has_history_ || steps_ % every_m_ == 0;
    resize(evo.second);
    const S half_dt2 = dt * dt / 2;
    const S vfac = first_order ? dt : 2 * dt;
    const auto P = detail::state_pointers(sys);
    std::array<S*, D> vp;
    for (int d = 0; d < D; ++d) vp[std::size_t(d)] = v_prev_[std::size_t(d)].data();
    S* rp = rho_prev_.data();
    detail::parallel_for(mov, [&](std::size_t i) {
      for (std::size_t d = 0; d < std::size_t(D); ++d) {
        const S vn = P.v[d][i];
        P.x[d][i] += dt * P.drift[d][i] + half_dt2 * P.a[d][i];
        P.v[d][i] = (first_order ? vn : vp[d][i]) + vfac * P.a[d][i];
        vp[d][i] = vn;
      }
    });
    detail::parallel_for(evo, [&](std::size_t i) {
      const S rn = P.rho[i];
      P.rho[i] = (first_order ? rn : rp[i]) + vfac * P.drho[i];
      rp[i] = rn;
    });
    has_history_ = true;
    ++steps_;
    return dt;
  }

  /// v^{n-1} and rho^{n-1} are live between steps: they follow the particles.
  void reorder(std::span<const std::uint32_t> order) {
    for (auto& c : v_prev_) detail::apply_order(c, order, scratch_);
    detail::apply_order(rho_prev_, order, scratch_);
  }

  /// Particles the history holds (0 before the first step).
  std::size_t history_size() const { return rho_prev_.size(); }
  /// Copies particle i's v^{n-1} and rho^{n-1} into out[0, D] (zeros before the first step).
  void history(std::size_t i, S* out) const {
    const bool held = i < rho_prev_.size();
    for (std::size_t d = 0; d < std::size_t(D); ++d) out[d] = held ? v_prev_[d][i] : S(0);
    out[D] = held ? rho_prev_[i] : S(0);
  }
  /// Sizes the history for n particles.
  void resize_history(std::size_t n) { resize(n); }
  /// Sets particle i's v^{n-1} and rho^{n-1} from in[0, D] (after resize_history).
  void set_history(std::size_t i, const S* in) {
    for (std::size_t d = 0; d < std::size_t(D); ++d) v_prev_[d][i] = in[d];
    rho_prev_[i] = in[D];
  }

  /// The checkpointed history: M, the step count and v^{n-1}, rho^{n-1}.
  void save_state(StateWriter& w) const {
    w.text(name);
    w.value(every_m_);
    w.value(steps_);
    w.value(has_history_);
    for (const auto& c : v_prev_) w.values(c);
    w.values(rho_prev_);
  }

  /// Reads what save_state wrote; throws checkpoint_error if the scheme or M differs.
  void load_state(StateReader& r) {
    r.expect_text(name, "integrator");
    const int m = r.value<int>("verlet every_m");
    if (m != every_m_) {
      throw checkpoint_error("sph: checkpoint verlet every_m is " + std::to_string(m) +
                             ", this run has " + std::to_string(every_m_));
    }
    steps_ = r.value<long>("verlet steps");
    has_history_ = r.value<bool>("verlet history flag");
    for (auto& c : v_prev_) c = r.values_up_to<S>(std::size_t(-1), "verlet v^{n-1}");
    rho_prev_ = r.values_up_to<S>(std::size_t(-1), "verlet rho^{n-1}");
  }

  /// Bytes held by v^{n-1} and rho^{n-1}.
  std::size_t storage_bytes() const {
    std::size_t bytes = rho_prev_.capacity() * sizeof(S);
    for (const auto& c : v_prev_) bytes += c.capacity() * sizeof(S);
    return bytes;
  }

 private:
  void resize(std::size_t n) {
    for (auto& c : v_prev_) c.resize(n);
    rho_prev_.resize(n);
  }

  int every_m_ = 40;
  long steps_ = 0;
  bool has_history_ = false;
  std::array<std::vector<S>, D> v_prev_;
  std::vector<S> rho_prev_;
  std::vector<S> scratch_;
};

}  // namespace sph
