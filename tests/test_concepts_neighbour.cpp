// Compile-time checks of the sph::NeighbourSearch concept: a minimal user-written search
// satisfies it, near misses do not, and the library's searches do.
#include <doctest/doctest.h>

#include <cstddef>
#include <span>
#include <vector>

#include <sph/core/types.hpp>
#include <sph/neighbour/brute_force.hpp>
#include <sph/neighbour/cell_list.hpp>
#include <sph/neighbour/concepts.hpp>

namespace {

/// The smallest search the concept accepts: an O(N^2) scan over stored positions.
template <class S, int D>
struct MinimalSearch {
  using scalar_type = S;
  static constexpr int dimension = D;

  void build(std::span<const sph::Vec<S, D>> positions) {
    points.assign(positions.begin(), positions.end());
  }
  S radius() const { return r; }
  std::size_t size() const { return points.size(); }

  template <class F>
  void for_each_neighbour(std::size_t i, F&& f) const {
    for (std::size_t j = 0; j < points.size(); ++j) {
      const sph::Vec<S, D> rij = points[i] - points[j];
      if (j != i && rij.squaredNorm() < r * r) f(j, rij, rij.squaredNorm());
    }
  }
  template <class F>
  void for_each_pair(F&& f) const {
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (std::size_t j = i + 1; j < points.size(); ++j) {
        const sph::Vec<S, D> rij = points[i] - points[j];
        if (rij.squaredNorm() < r * r) f(i, j, rij, rij.squaredNorm());
      }
    }
  }

  S r = S(1);
  std::vector<sph::Vec<S, D>> points;
};

/// Everything but for_each_pair.
struct NoPairs {
  using scalar_type = double;
  static constexpr int dimension = 3;
  void build(std::span<const sph::Vec<double, 3>>) {}
  double radius() const { return 1.0; }
  std::size_t size() const { return 0; }
  template <class F>
  void for_each_neighbour(std::size_t, F&&) const {}
};

/// radius() returns the wrong type (float for a double search).
struct WrongRadiusType : NoPairs {
  float radius() const { return 1.0f; }
  template <class F>
  void for_each_pair(F&&) const {}
};

/// for_each_neighbour takes a callback that does not accept (j, r_ij, r2).
struct WrongVisitor : NoPairs {
  void for_each_neighbour(std::size_t, void (*)(std::size_t)) const {}
  template <class F>
  void for_each_pair(F&&) const {}
};

/// build() is missing.
struct NoBuild {
  using scalar_type = double;
  static constexpr int dimension = 2;
  double radius() const { return 1.0; }
  std::size_t size() const { return 0; }
  template <class F>
  void for_each_neighbour(std::size_t, F&&) const {}
  template <class F>
  void for_each_pair(F&&) const {}
};

/// An integer scalar type.
struct IntegerScalar : NoBuild {
  using scalar_type = int;
};

}  // namespace

static_assert(sph::NeighbourSearch<MinimalSearch<double, 3>>,
              "a minimal user-written search must satisfy NeighbourSearch (double, 3D)");
static_assert(sph::NeighbourSearch<MinimalSearch<float, 2>>,
              "a minimal user-written search must satisfy NeighbourSearch (float, 2D)");
static_assert(!sph::NeighbourSearch<NoPairs>, "a search without for_each_pair is rejected");
static_assert(!sph::NeighbourSearch<WrongRadiusType>,
              "radius() must return exactly the scalar type");
static_assert(!sph::NeighbourSearch<WrongVisitor>,
              "for_each_neighbour must accept a (j, r_ij, r2) callable");
static_assert(!sph::NeighbourSearch<NoBuild>, "a search without build(positions) is rejected");
static_assert(!sph::NeighbourSearch<IntegerScalar>, "the scalar type must be floating point");
static_assert(!sph::NeighbourSearch<int>, "a non-class type is not a neighbour search");

static_assert(sph::NeighbourSearch<sph::CellList<float, 2>>, "CellList<float, 2> is a NeighbourSearch");
static_assert(sph::NeighbourSearch<sph::CellList<float, 3>>, "CellList<float, 3> is a NeighbourSearch");
static_assert(sph::NeighbourSearch<sph::CellList<double, 2>>, "CellList<double, 2> is a NeighbourSearch");
static_assert(sph::NeighbourSearch<sph::CellList<double, 3>>, "CellList<double, 3> is a NeighbourSearch");
static_assert(sph::NeighbourSearch<sph::BruteForce<float, 3>>,
              "BruteForce<float, 3> is a NeighbourSearch");
static_assert(sph::NeighbourSearch<sph::BruteForce<double, 2>>,
              "BruteForce<double, 2> is a NeighbourSearch");

TEST_CASE("NeighbourSearch concept checks compile") {
  // The checks are the static_asserts above; this case only makes the file part of the run.
  MinimalSearch<double, 2> search;
  const std::vector<sph::Vec<double, 2>> points{{0.0, 0.0}, {0.5, 0.0}, {2.0, 0.0}};
  search.build(points);
  std::size_t pairs = 0;
  search.for_each_pair([&](std::size_t, std::size_t, const sph::Vec<double, 2>&, double) { ++pairs; });
  CHECK(pairs == 1);
}
