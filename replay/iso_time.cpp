#include "replay/iso_time.hpp"

namespace rimu::replay {
namespace {

constexpr std::int64_t kMicrosPerDay = 86'400'000'000;

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

// Howard Hinnant's civil_from_days: days since 1970-01-01 to a proleptic Gregorian date.
void civil_from_days(std::int64_t z, std::int64_t& y, unsigned& m, unsigned& d) {
  z += 719468;
  const std::int64_t era = floor_div(z, 146097);
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y = static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2 ? 1 : 0);
}

// The inverse of civil_from_days.
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = floor_div(y, 400);
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

bool digits(std::string_view s, std::size_t at, std::size_t count, unsigned& out) {
  out = 0;
  for (std::size_t i = at; i < at + count; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    out = out * 10 + static_cast<unsigned>(s[i] - '0');
  }
  return true;
}

void put(char* out, std::uint64_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) {
    out[i] = static_cast<char>('0' + value % 10);
    value /= 10;
  }
}

}  // namespace

IsoTime iso_time_utc(std::int64_t time_ns) {
  const std::int64_t us = floor_div(time_ns, 1000);
  std::int64_t days = floor_div(us, kMicrosPerDay);
  auto in_day = static_cast<std::uint64_t>(us - days * kMicrosPerDay);
  std::int64_t year = 0;
  unsigned month = 1;
  unsigned day = 1;
  civil_from_days(days, year, month, day);
  if (year < 0) {
    year = 0, month = 1, day = 1, in_day = 0;
  } else if (year > 9999) {
    year = 9999, month = 12, day = 31, in_day = static_cast<std::uint64_t>(kMicrosPerDay - 1);
  }
  IsoTime t;
  char* p = t.text.data();
  put(p, static_cast<std::uint64_t>(year), 4);
  p[4] = '-';
  put(p + 5, month, 2);
  p[7] = '-';
  put(p + 8, day, 2);
  p[10] = 'T';
  const std::uint64_t seconds = in_day / 1'000'000;
  put(p + 11, seconds / 3600, 2);
  p[13] = ':';
  put(p + 14, seconds / 60 % 60, 2);
  p[16] = ':';
  put(p + 17, seconds % 60, 2);
  p[19] = '.';
  put(p + 20, in_day % 1'000'000, 6);
  p[26] = 'Z';
  p[27] = '\0';
  return t;
}

std::optional<std::int64_t> parse_iso_time(std::string_view s) {
  if (s.size() != kIsoTimeLength || s[4] != '-' || s[7] != '-' || s[10] != 'T' || s[13] != ':' || s[16] != ':' ||
      s[19] != '.' || s[26] != 'Z') {
    return std::nullopt;
  }
  unsigned year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, micro = 0;
  if (!digits(s, 0, 4, year) || !digits(s, 5, 2, month) || !digits(s, 8, 2, day) || !digits(s, 11, 2, hour) ||
      !digits(s, 14, 2, minute) || !digits(s, 17, 2, second) || !digits(s, 20, 6, micro)) {
    return std::nullopt;
  }
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60) return std::nullopt;
  const std::int64_t days = days_from_civil(year, month, day);
  const std::int64_t seconds = days * 86'400 + std::int64_t{hour} * 3600 + std::int64_t{minute} * 60 + second;
  return (seconds * 1'000'000 + micro) * 1000;
}

}  // namespace rimu::replay
