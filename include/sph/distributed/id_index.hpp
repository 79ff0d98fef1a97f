#pragma once
/// \file
/// A map from particle ids to the local indices of a rank's arrays, sized by the particles the
/// rank holds rather than by the whole run: open addressing with linear probing (Knuth, The Art
/// of Computer Programming, vol. 3, section 6.4, algorithm L), at most half full, the slot of an
/// id found by Fibonacci hashing (ibid.: multiply by 2^64 / phi, keep the top bits).
#include <cstddef>
#include <cstdint>
#include <sph/core/error.hpp>
#include <vector>

namespace sph::distributed {

/// Ids to local indices (both 32-bit; UINT32_MAX is neither a valid id nor a valid index).
class IdIndex {
 public:
  /// What find returns for an id that is not held.
  static constexpr std::uint32_t absent = UINT32_MAX;

  /// Empties the index and makes room for n ids: 2 to 4 slots of 8 bytes per id.
  void reset(std::size_t n) {
    int bits = 1;
    while ((std::size_t(1) << bits) < 2 * n) ++bits;
    shift_ = 64 - bits;
    mask_ = (std::size_t(1) << bits) - 1;
    slots_.assign(mask_ + 1, Slot{absent, absent});
    held_ = 0;
    capacity_ = n;
  }

  /// Adds id, which the index does not hold yet, at index. At most reset's n ids.
  void insert(std::uint32_t id, std::uint32_t index) {
    require(id != absent, "id", id, "must be < 2^32 - 1");
    require(held_ < capacity_, "ids in the index", held_ + 1,
            "must be at most what reset made room for");
    std::size_t k = home(id);
    while (slots_[k].id != absent) k = (k + 1) & mask_;
    slots_[k] = Slot{id, index};
    ++held_;
  }

  /// The index of id, or absent.
  std::uint32_t find(std::uint32_t id) const {
    for (std::size_t k = home(id);; k = (k + 1) & mask_) {
      if (slots_[k].id == id) return slots_[k].index;
      if (slots_[k].id == absent) return absent;
    }
  }

 private:
  struct Slot {
    std::uint32_t id, index;
  };
  std::size_t home(std::uint32_t id) const {
    return std::size_t((std::uint64_t(id) * 0x9E3779B97F4A7C15ull) >> shift_);
  }

  std::vector<Slot> slots_{Slot{absent, absent}, Slot{absent, absent}};
  int shift_ = 63;
  std::size_t mask_ = 1;
  std::size_t held_ = 0, capacity_ = 0;
};

}  // namespace sph::distributed
