// A HealthServer on a real Unix socket in a temporary directory, its io_context on a thread.
#pragma once

#include <gtest/gtest.h>

#include <optional>

#include "daemon/server/health_server.hpp"
#include "tests/server/server_test_support.hpp"

namespace rimu::daemon::testing {

class HealthServerFixture : public ::testing::Test {
 protected:
  HealthServerSettings default_settings() const {
    HealthServerSettings s;
    s.unix_path = socket_path();
    s.release = "9.9.9-test";
    return s;
  }

  void start_server(HealthServerSettings settings) {
    settings_ = settings;
    io_.run([&] {
      server_.emplace(io_.io(), settings, provider_);
      server_->start();
    });
  }
  void start_server() { start_server(default_settings()); }

  void TearDown() override {
    io_.run([&] { server_.reset(); });
  }

  std::string socket_path() const { return dir_.file("rimud.sock"); }

  // Connects and consumes the VERSION greeting, checking it.
  LineClient connect() {
    LineClient client = LineClient::connect_unix(socket_path());
    const auto version = client.read_json();
    EXPECT_EQ(version.value("class", ""), "VERSION");
    return client;
  }

  void publish(const nlohmann::json& health, bool changed, std::uint64_t epoch) {
    io_.run([&] { server_->publish(health, changed, epoch); });
  }
  HealthServerCounters counters() {
    return io_.run([&] { return server_->counters(); });
  }
  std::size_t client_count() const { return server_->client_count(); }

  TempDir dir_;
  IoThread io_;
  ScriptedHealthProvider provider_;
  HealthServerSettings settings_;
  std::optional<HealthServer> server_;
};

}  // namespace rimu::daemon::testing
