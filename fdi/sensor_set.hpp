#pragma once
// A set of sensors as a bitmask over 0-based sensor indices. Availability masks, FDI groups
// and isolated sets are all SensorSets, so set algebra costs one instruction and the hot path
// never allocates.

#include <bit>
#include <cstdint>
#include <initializer_list>

namespace rimu::fdi {

inline constexpr int kMinSensors = 4;
inline constexpr int kMaxSensors = 16;
inline constexpr int kMaxPairs = kMaxSensors * (kMaxSensors - 1) / 2;

class SensorSet {
 public:
  constexpr SensorSet() = default;
  constexpr explicit SensorSet(std::uint32_t bits) : bits_(bits) {}
  constexpr SensorSet(std::initializer_list<int> indices) {
    for (int k : indices) bits_ |= bit(k);
  }

  static constexpr SensorSet first(int count) { return SensorSet(count >= 32 ? ~0U : ((1U << count) - 1U)); }

  constexpr std::uint32_t bits() const { return bits_; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr int size() const { return std::popcount(bits_); }
  constexpr bool contains(int k) const { return (bits_ & bit(k)) != 0; }
  constexpr SensorSet with(int k) const { return SensorSet(bits_ | bit(k)); }
  constexpr SensorSet without(int k) const { return SensorSet(bits_ & ~bit(k)); }
  constexpr SensorSet without(SensorSet other) const { return SensorSet(bits_ & ~other.bits_); }
  constexpr SensorSet operator&(SensorSet other) const { return SensorSet(bits_ & other.bits_); }
  constexpr SensorSet operator|(SensorSet other) const { return SensorSet(bits_ | other.bits_); }
  constexpr bool is_subset_of(SensorSet other) const { return (bits_ & ~other.bits_) == 0; }
  // Lowest index in the set; -1 when empty.
  constexpr int lowest() const { return bits_ == 0 ? -1 : std::countr_zero(bits_); }

  friend constexpr bool operator==(SensorSet, SensorSet) = default;

  class iterator {
   public:
    constexpr explicit iterator(std::uint32_t rest) : rest_(rest) {}
    constexpr int operator*() const { return std::countr_zero(rest_); }
    constexpr iterator& operator++() {
      rest_ &= rest_ - 1U;
      return *this;
    }
    friend constexpr bool operator==(iterator, iterator) = default;

   private:
    std::uint32_t rest_;
  };
  constexpr iterator begin() const { return iterator(bits_); }
  constexpr iterator end() const { return iterator(0); }

 private:
  static constexpr std::uint32_t bit(int k) { return 1U << static_cast<unsigned>(k); }
  std::uint32_t bits_ = 0;
};

// Index of the unordered pair {i, j} (i != j, 0-based, below kMaxSensors) in a table of
// kMaxPairs entries; independent of the sensor count so tables need no re-indexing.
constexpr int pair_index(int i, int j) {
  if (i > j) {
    const int t = i;
    i = j;
    j = t;
  }
  return j * (j - 1) / 2 + i;
}

}  // namespace rimu::fdi
