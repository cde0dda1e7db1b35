#pragma once
// What every HEALTH object must look like (docs/protocol.md, docs/daemon.md), checked field
// by field so a test names the field that is wrong.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace rimu::test {

// "2025-12-06T05:46:40.123456Z", character class by character class (std::regex trips a
// GCC 12 false -Wmaybe-uninitialized in the sanitizer build).
inline bool is_iso_time(const nlohmann::json& j) {
  if (!j.is_string()) return false;
  const std::string s = j.get<std::string>();
  const std::string pattern = "dddd-dd-ddTdd:dd:dd.ddddddZ";
  if (s.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool ok = pattern[i] == 'd' ? (s[i] >= '0' && s[i] <= '9') : s[i] == pattern[i];
    if (!ok) return false;
  }
  return true;
}

inline void expect_health_shape(const nlohmann::json& h, int node_count, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_TRUE(h.is_object());
  EXPECT_EQ(h.value("class", ""), "HEALTH");
  EXPECT_TRUE(is_iso_time(h["time"]) || (h["time"].is_null() && h["epoch"] == 0)) << h["time"];
  EXPECT_TRUE(h["epoch"].is_number_unsigned());
  EXPECT_TRUE(h["detector"].is_string());
  EXPECT_TRUE(h["method"].is_string());
  ASSERT_TRUE(h["sensors"].is_array());
  ASSERT_EQ(h["sensors"].size(), static_cast<std::size_t>(node_count));
  static const std::set<std::string> states{"ok", "suspect", "faulty", "stale", "invalid", "settling"};
  for (std::size_t i = 0; i < h["sensors"].size(); ++i) {
    const nlohmann::json& s = h["sensors"][i];
    EXPECT_EQ(s["id"], i + 1);
    EXPECT_TRUE(s["state"].is_string() && states.count(s["state"].get<std::string>()) == 1) << s["state"];
    EXPECT_TRUE(s["reason"].is_string());
    EXPECT_TRUE(s["since"].is_null() || is_iso_time(s["since"])) << s["since"];
    EXPECT_TRUE(s["fault_estimate"].is_number());
    EXPECT_TRUE(s["bias_estimate"].is_number());
    EXPECT_TRUE(s["confidence"].is_number());
  }
  ASSERT_TRUE(h["fault"].is_object());
  EXPECT_TRUE(h["fault"]["capability"].is_string());
  EXPECT_TRUE(h["fault"]["not_isolable"].is_boolean());
  EXPECT_TRUE(h["specific_force"].is_null() || (h["specific_force"].is_array() && h["specific_force"].size() == 3));
  ASSERT_TRUE(h["bus"].is_object());
  EXPECT_TRUE(h["bus"]["state"].is_string());
  EXPECT_TRUE(h["bus"]["sources"].is_array());
}

}  // namespace rimu::test
