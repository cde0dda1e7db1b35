#pragma once
// Reads typed values off the front of a fuzzer's input. Once the bytes run out every read
// returns zero (or the range's low end), so a short input still drives a whole, valid run
// and libFuzzer's mutations of a byte keep meaning the same field.
//
// Our own rather than clang's FuzzedDataProvider: the same targets also build with g++ as
// corpus replays (replay_main.cpp), and that header lives in clang's resource directory.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace rimu::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::size_t remaining() const { return size_ - pos_; }

  template <typename T>
  T take() {
    static_assert(std::is_integral_v<T>);
    using U = std::make_unsigned_t<T>;
    U value = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      value = static_cast<U>(value | (static_cast<U>(byte()) << (8U * i)));
    }
    return static_cast<T>(value);
  }

  // Uniform enough over [low, high] for a fuzzer's purposes (modulo bias is irrelevant here).
  template <typename T>
  T in_range(T low, T high) {
    static_assert(std::is_integral_v<T>);
    using U = std::make_unsigned_t<T>;
    const U span = static_cast<U>(static_cast<U>(high) - static_cast<U>(low));
    U r = take<U>();
    if (span != static_cast<U>(~U{0})) r = static_cast<U>(r % static_cast<U>(span + 1U));
    return static_cast<T>(static_cast<U>(static_cast<U>(low) + r));
  }

  bool flag() { return (byte() & 1U) != 0; }

  // Up to `max` bytes (fewer when the input ends).
  std::span<const std::uint8_t> bytes(std::size_t max) {
    const std::size_t n = max < remaining() ? max : remaining();
    const std::span<const std::uint8_t> out(data_ + pos_, n);
    pos_ += n;
    return out;
  }

  std::string_view text(std::size_t max) {
    const auto b = bytes(max);
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }

 private:
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : std::uint8_t{0}; }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace rimu::fuzz
