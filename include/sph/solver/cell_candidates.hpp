#pragma once
/// \file
/// The candidates of one cell's particles, gathered once per cell: the particles of the
/// cell's neighbour runs that lie within R of the bounding box of the cell's own particles,
/// packed into one contiguous list per buffer (fluid and mirror ghosts; boundary). Every
/// particle of the cell then tests one list instead of its 9 runs (3 in 2D) per group:
/// about 0.69 of the candidates of the 27-cell stencil in 3D (the Minkowski sum of a cell and
/// a ball of radius R against the stencil's cube), in one loop whose remainder is paid once,
/// not once per run. The lists keep the order of the runs, so the neighbours each particle
/// packs, and the order of its sums, are those of the runs themselves.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sph/core/types.hpp>
#include <sph/solver/avx512.hpp>
#include <sph/solver/compaction.hpp>
#include <type_traits>
#include <vector>

namespace sph::detail {

/// Packed candidates: image positions (x_j plus the periodic shift of its run) and indices.
template <std::floating_point S>
struct CandidateList {
  /// Room kept past n, so that one vector of candidates can always be stored.
  static constexpr std::size_t slack = 16;
  std::vector<S> x, y, z;
  std::vector<std::uint32_t> j;
  std::size_t n = 0;

  /// Makes room for `more` candidates past n.
  void reserve_more(std::size_t more) {
    const std::size_t need = n + more + slack;
    if (need <= j.size()) return;
    const std::size_t size = std::max(need, 2 * j.size());
    x.resize(size);
    y.resize(size);
    z.resize(size);
    j.resize(size);
  }
};

/// The bounding box of a cell's particles, [lo, hi] per axis (axis 2 unused in 2D), and the
/// squared reach of their candidates.
template <std::floating_point S>
struct CellBox {
  std::array<S, 3> lo{}, hi{};
  S reach2 = 0;
};

/// Sets box.reach2 to (R + margin)^2 for the box's lo and hi (axes [0, D)), the margin (16
/// units in the last place of the largest coordinate) being more than the rounding of any pair
/// distance computed near the box: a candidate the box test drops is never within R of a point
/// of the box, as computed by the pair test.
template <int D, std::floating_point S>
void set_reach(CellBox<S>& box, S R) {
  S extent = R;
  for (int d = 0; d < D; ++d) {
    extent = std::max({extent, std::abs(box.lo[std::size_t(d)]), std::abs(box.hi[std::size_t(d)])});
  }
  const S reach = R + 16 * std::numeric_limits<S>::epsilon() * extent;
  box.reach2 = reach * reach;
}

/// The box of the particles [ib, ie) of s (a non-empty range) at their current positions,
/// with the reach of set_reach.
template <class Store, std::floating_point S>
CellBox<S> cell_box(const Store& s, std::size_t ib, std::size_t ie, S R) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  CellBox<S> box;
  for (int d = 0; d < D; ++d) {
    const S* x = s.x[std::size_t(d)].data();
    const auto [lo, hi] = std::minmax_element(x + ib, x + ie);
    box.lo[std::size_t(d)] = *lo;
    box.hi[std::size_t(d)] = *hi;
  }
  set_reach<D>(box, R);
  return box;
}

/// Appends to list every particle j in [jb, je) of the arrays (sx, sy, sz) whose image
/// x_j + shift lies within reach of box (squared distance to it below box.reach2), with
/// index j.
template <std::floating_point S, int D>
void append_near_box(const CellBox<S>& box, const Vec<S, D>& shift, const S* sx, const S* sy,
                     const S* sz, std::size_t jb, std::size_t je, CandidateList<S>& list) {
  const S reach2 = box.reach2;
  if (je <= jb) return;
  list.reserve_more(je - jb);
  const bool shifted = !shift.isZero();
  const S s0 = shift[0], s1 = shift[1], s2 = D == 3 ? shift[D - 1] : S(0);
  std::size_t n = list.n, j = jb;
#if defined(SPH_AVX512)
  if constexpr (std::is_same_v<S, float> || std::is_same_v<S, double>) {
    using A = Avx512<S>;
    const auto zero = A::zero(), vr2 = A::set1(reach2);
    const typename A::Vec lo[3] = {A::set1(box.lo[0]), A::set1(box.lo[1]), A::set1(box.lo[2])};
    const typename A::Vec hi[3] = {A::set1(box.hi[0]), A::set1(box.hi[1]), A::set1(box.hi[2])};
    const typename A::Vec sv[3] = {A::set1(s0), A::set1(s1), A::set1(s2)};
    const S* src[3] = {sx, sy, sz};
    S* dst[3] = {list.x.data(), list.y.data(), list.z.data()};
    for (; j < je; j += A::lanes) {
      const auto valid = A::first(je - j);
      typename A::Vec p[3];
      auto d2 = zero;
      for (int d = 0; d < D; ++d) {
        p[d] = A::load(valid, src[d] + j);
        if (shifted) p[d] = A::add(p[d], sv[d]);
        const auto gap = A::max(A::max(A::sub(lo[d], p[d]), A::sub(p[d], hi[d])), zero);
        d2 = d == 0 ? A::mul(gap, gap) : A::fmadd(gap, gap, d2);
      }
      const auto keep = A::less(valid, d2, vr2);
      for (int d = 0; d < D; ++d) A::store_packed(dst[d] + n, keep, p[d]);
      A::store_packed(list.j.data() + n, keep, A::iota(j));
      n += std::size_t(A::count(keep));
    }
    list.n = n;
    return;
  }
#endif
  for (; j < je; ++j) {
    const S p[3] = {shifted ? sx[j] + s0 : sx[j], shifted ? sy[j] + s1 : sy[j],
                    D == 3 ? (shifted ? sz[j] + s2 : sz[j]) : S(0)};
    S d2 = 0;
    for (int d = 0; d < D; ++d) {
      const S g =
          std::max(std::max(box.lo[std::size_t(d)] - p[d], p[d] - box.hi[std::size_t(d)]), S(0));
      d2 += g * g;
    }
    list.x[n] = p[0];
    list.y[n] = p[1];
    list.z[n] = p[2];
    list.j[n] = std::uint32_t(j);
    n += d2 < reach2 ? 1 : 0;
  }
  list.n = n;
}

/// Appends to buf every candidate of list within R of (xi, yi, zi) (r2max = R^2), calling
/// flush() whenever buf is full; flush must empty it.
template <std::floating_point S, int D, class Flush>
inline __attribute__((always_inline)) void gather_listed(S xi, S yi, S zi,
                                                         const CandidateList<S>& list, S r2max,
                                                         NeighbourBuffer<S>& buf, Flush&& flush) {
  for (std::size_t k = 0; k < list.n;) {
    k = compact<S, D>(xi, yi, zi, list.x.data(), list.y.data(), list.z.data(), list.j.data(), k,
                      list.n, r2max, buf);
    if (buf.full()) flush();
  }
}

}  // namespace sph::detail
