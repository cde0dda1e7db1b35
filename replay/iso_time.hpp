#pragma once
// Host times (CLOCK_REALTIME nanoseconds) as docs/protocol.md writes them:
// "2025-12-06T05:46:40.123456Z", ISO-8601 UTC with microseconds. Pure arithmetic (no time
// zone database, no locale), so it is the same on every machine and costs no allocation.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace rimu::replay {

inline constexpr std::size_t kIsoTimeLength = 27;  // "YYYY-MM-DDTHH:MM:SS.uuuuuuZ"

struct IsoTime {
  std::array<char, kIsoTimeLength + 1> text{};
  std::string_view view() const { return {text.data(), kIsoTimeLength}; }
};

// Truncates to the microsecond (toward the past, also before 1970). Years outside
// 0000..9999 are clamped to the range's ends.
IsoTime iso_time_utc(std::int64_t time_ns);
inline std::string iso_time_string(std::int64_t time_ns) { return std::string(iso_time_utc(time_ns).view()); }

// The inverse, for exactly that form (a journal being replayed); nullopt for anything else.
std::optional<std::int64_t> parse_iso_time(std::string_view text);

}  // namespace rimu::replay
