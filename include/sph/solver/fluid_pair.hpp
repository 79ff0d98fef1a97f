#pragma once
/// \file
/// The per-pair body of the fluid pass: what one fluid particle a sums over a buffer of packed
/// neighbours b. Continuity (the seed paper's Eq. 6) and momentum with pressure, viscosity and
/// SPS stress (Eqs. 8-13), the tensile, density diffusion and transport terms of the composed
/// components, the sums of particle shifting when it is composed (ShiftSums), and the quantities
/// the time step and the monitor need. The physics of each term is the component's
/// (viscosity.terms, tensile.pair_term, density.rate, transport.pair_weight); this file only sums
/// them, in a loop the compiler vectorises.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sph/density/concepts.hpp>
#include <sph/solver/avx512.hpp>
#include <sph/solver/compaction.hpp>
#include <sph/solver/particle_store.hpp>
#include <sph/viscosity/concepts.hpp>
#include <type_traits>

namespace sph::detail {

/// Accumulators of one fluid particle's sums.
template <std::floating_point S>
struct FluidSums {
  S ax = 0, ay = 0, az = 0;
  S dr = 0;
  S xx = 0, xy = 0, xz = 0;  ///< transport sum
  S cx = 0, cy = 0, cz = 0;  ///< shifting: sum_b grad_a W_ab / rho_b (times m: grad C)
  S div = 0;                 ///< shifting: -sum_b r_ab . grad_a W_ab / rho_b (times m: div r)
  S mu_max = 0;              ///< max |h v_ab . r_ab / (r_ab^2 + eta^2)|, for dt_cv
  S r2_min = std::numeric_limits<S>::max();
  S pairs = 0;
};

/// Raw pointers to the arrays a pair loop reads for neighbour j.
template <std::floating_point S, int D>
struct Source {
  std::array<const S*, D> x, v;
  const S* rho;
  const S* pr;
  const StressRecord<S, D>* tau;  ///< null without SPS
};

template <class Store>
auto source(const Store& s) {
  using S = typename Store::Vector::Scalar;
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  Source<S, D> src{};
  for (int d = 0; d < D; ++d) {
    src.x[std::size_t(d)] = s.x[std::size_t(d)].data();
    src.v[std::size_t(d)] = s.v[std::size_t(d)].data();
  }
  src.rho = s.rho.data();
  src.pr = s.pr.data();
  if constexpr (Store::has_sps) src.tau = s.tau.data();
  return src;
}

/// The row length of stage_stress's output: one buffer's pairs, 64-byte aligned rows.
template <std::floating_point S>
inline constexpr std::size_t stress_stride = std::size_t(NeighbourBuffer<S>::capacity +
                                                         NeighbourBuffer<S>::slack);

/// Writes out[q * stress_stride + k] = component q of the stress record of neighbour buf.j[k],
/// for k < buf.n rounded up to 16 (the lanes beyond buf.n read particle i's record).
template <int TauSize, std::floating_point S, int D>
inline void stage_stress([[maybe_unused]] const StressRecord<S, D>* records,
                         [[maybe_unused]] const NeighbourBuffer<S>& buf,
                         [[maybe_unused]] std::size_t i, [[maybe_unused]] S* out) {
#if defined(SPH_AVX512)
  if constexpr (transposes_stress<S, D>) {
    static_assert(stress_stride<S> % 16 == 0, "each row must stay 64-byte aligned");
    const float* base = records[0].c;
    int k0 = 0;
    for (; k0 + 16 <= buf.n; k0 += 16) {
      Avx512<float>::load_records_transposed<TauSize>(base, buf.j + k0, out + k0, stress_stride<S>);
    }
    if (k0 < buf.n) {
      std::uint32_t last[16];
      for (int l = 0; l < 16; ++l) last[l] = k0 + l < buf.n ? buf.j[k0 + l] : std::uint32_t(i);
      Avx512<float>::load_records_transposed<TauSize>(base, last, out + k0, stress_stride<S>);
    }
  }
#endif
}

/// The viscosity of the pairs of a fluid particle with a fluid neighbour (JFluid) or with a
/// boundary particle: the latter is the component's wall_viscosity() where it has one.
template <bool JFluid, Viscosity V>
inline decltype(auto) pair_viscosity(const V& visc) {
  if constexpr (!JFluid && WallViscosity<V>) {
    return visc.wall_viscosity();
  } else {
    return (visc);
  }
}

/// Sums of fluid particle i over the packed neighbours in buf. JFluid: the neighbours are
/// fluid or mirror ghosts (density diffusion and transport apply, SPS stress is read);
/// otherwise boundary particles. h: smoothing length (eta^2 = 0.01 h^2 in dt_cv's mu).
template <bool JFluid, class Comp, class Store, class Src, std::floating_point S>
inline void fluid_pair_sums(const Comp& c, const Store& s, S h, std::size_t i, const Src& src,
                            const NeighbourBuffer<S>& buf, FluidSums<S>& out) {
  // (most fluid particles have no boundary neighbour: skip the set-up and the reductions)
  if (buf.n == 0) return;
  using ViscosityT = typename Comp::viscosity_type;
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  constexpr int tau_size = Store::tau_size;
  constexpr bool uses_sps = Store::has_sps;
  constexpr bool uses_xsph = Store::has_xsph;
  constexpr bool uses_diffusion = Comp::density_type::diffuses;
  constexpr bool uses_tensile = Comp::tensile_type::enabled;
  constexpr bool uses_shifting = Comp::shifting_type::enabled;
  const S vxi = s.v[0][i], vyi = s.v[1][i], vzi = D == 3 ? s.v[D - 1][i] : S(0);
  const S rhoi = s.rho[i], pri = s.pr[i];
  std::array<S, tau_size> taui{};
  if constexpr (uses_sps) {
    for (int k = 0; k < tau_size; ++k) taui[std::size_t(k)] = s.tau[i].c[k];
  }
  const S eta2 = pair_eta2(h);
  const std::size_t ghost0 = s.nb + s.nf;
  const auto& kernel = c.kernel;
  const auto& visc = pair_viscosity<JFluid>(c.viscosity);
  const auto& dens = c.density;
  const auto& transport = c.transport;
  const auto& tensile = c.tensile;
  const S* svx = src.v[0];
  const S* svy = src.v[1];
  const S* svz = src.v[D - 1];
  const S* srho = src.rho;
  const S* spr = src.pr;
  // tau_b of the fluid neighbours: with AVX-512 (float, 3D) the records of each 16 are loaded
  // whole and transposed into tau_j (avx512.hpp), which the loop reads in order; otherwise the
  // loop reads the records by index
  constexpr bool staged = uses_sps && JFluid && transposes_stress<S, D>;
  alignas(64) S tau_j[staged ? tau_size : 1][staged ? stress_stride<S> : 1];
  if constexpr (staged) stage_stress<tau_size>(src.tau, buf, i, &tau_j[0][0]);
  const StressRecord<S, D>* const stau = src.tau;
  S ax = 0, ay = 0, az = 0, dr = 0, xx = 0, xy = 0, xz = 0, mu_max = 0, pairs = 0;
  S cx = 0, cy = 0, cz = 0, div = 0;
  S r2_min = std::numeric_limits<S>::max();
#pragma omp simd reduction(+ : ax, ay, az, dr, xx, xy, xz, pairs, cx, cy, cz, div) \
    reduction(max : mu_max) reduction(min : r2_min)
  for (int k = 0; k < buf.n; ++k) {
    // (a 64-bit index: GCC gathers with two vgatherqps per 16 lanes; the 32-bit index's single
    // vgatherdps measured 7 % slower on this Zen 4 machine, docs/performance.md)
    const std::size_t j = buf.j[k];
    const S rx = buf.rx[k], ry = buf.ry[k], rz = buf.rz[k];
    const S r2 = squared_distance<D>(rx, ry, rz);
    const S r = std::sqrt(r2);
    const S fac = kernel.grad_factor(r);  // 0 beyond the support: no mask needed
    const S vx = vxi - svx[j], vy = vyi - svy[j];
    const S vz = D == 3 ? vzi - svz[j] : S(0);
    const S vr = vx * rx + vy * ry + vz * rz;
    const S rhoj = srho[j];
    dr += fac * vr;
    const S prj = spr[j];
    S pterm = pri + prj;
    // W_ab, evaluated once for the terms that need it (zero beyond the support)
    [[maybe_unused]] const S w = (uses_tensile || (uses_xsph && JFluid)) ? kernel.w(r) : S(0);
    if constexpr (uses_tensile) pterm += tensile.pair_term(pri, prj, w);
    const ViscousTerms<S> vt = visc.terms(PairState<S>{vr, r2, fac, rhoi, rhoj});
    if constexpr (ViscosityT::has_pi) pterm += vt.pi;
    S gx = -pterm * fac * rx, gy = -pterm * fac * ry, gz = -pterm * fac * rz;
    if constexpr (ViscosityT::has_lambda) {
      gx += vt.lambda * vx;
      gy += vt.lambda * vy;
      gz += vt.lambda * vz;
    }
    if constexpr (uses_sps) {
      // (tau_a/rho_a^2 + tau_b/rho_b^2) . grad_a W, tau stored divided by rho^2; boundary
      // particles carry no SPS stress.
      // (a plain array filled element by element: GCC 12 does not vectorise a loop with the
      // aggregate copy std::array<S, tau_size> t = taui, docs/performance.md)
      S t[tau_size];
      for (int q = 0; q < tau_size; ++q) {
        t[q] = taui[std::size_t(q)];
        if constexpr (staged) {
          t[q] += tau_j[q][k];
        } else if constexpr (JFluid) {
          t[q] += stau[j].c[q];
        }
      }
      if constexpr (D == 3) {
        gx += fac * (t[0] * rx + t[3] * ry + t[4] * rz);
        gy += fac * (t[3] * rx + t[1] * ry + t[5] * rz);
        gz += fac * (t[4] * rx + t[5] * ry + t[2] * rz);
      } else {
        gx += fac * (t[0] * rx + t[2] * ry);
        gy += fac * (t[2] * rx + t[1] * ry);
      }
    }
    ax += gx;
    ay += gy;
    az += gz;
    if constexpr (uses_diffusion && JFluid) {
      dr += dens.rate(DiffusionPair<S>{rhoi, rhoj, D == 3 ? rz : ry, r2, fac});
    }
    if constexpr (uses_xsph && JFluid) {
      const S weight = transport.pair_weight(w, rhoi, rhoj);
      xx -= weight * vx;
      xy -= weight * vy;
      xz -= weight * vz;
    }
    if constexpr (uses_shifting) {
      // every neighbour counts, walls and mirror ghosts as fluid (shifting/concepts.hpp)
      const S fv = fac / rhoj;
      cx += fv * rx;
      cy += fv * ry;
      if constexpr (D == 3) cz += fv * rz;
      div -= fv * r2;
    }
    mu_max = std::max(mu_max, std::abs(h * vr / (r2 + eta2)));
    const bool other = j != i && j < ghost0;  // a particle, not itself or a mirror image
    r2_min = std::min(r2_min, other ? r2 : std::numeric_limits<S>::max());
    pairs += other ? S(1) : S(0);
  }
  out.ax += ax;
  out.ay += ay;
  out.az += az;
  out.dr += dr;
  out.xx += xx;
  out.xy += xy;
  out.xz += xz;
  out.cx += cx;
  out.cy += cy;
  out.cz += cz;
  out.div += div;
  out.mu_max = std::max(out.mu_max, mu_max);
  out.r2_min = std::min(out.r2_min, r2_min);
  out.pairs += pairs;
}

}  // namespace sph::detail
