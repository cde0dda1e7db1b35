// rimuctl: a person's (and a script's) view of a running rimud, over the health socket.
// Exit status (man/rimuctl.1.scd): 0 done; 1 rimud refused or reported an error; 2 rimud could
// not be reached or sent what rimuctl cannot read; 3 `watch` ended because rimud closed the
// connection (its replay ended, or it stopped); 64 (EX_USAGE) a usage error.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

#include "daemon/protocol/health_protocol.hpp"
#include "tools/rimuctl/flight_report.hpp"
#include "tools/rimuctl/health_connection.hpp"
#include "tools/rimuctl/health_report.hpp"

namespace {

constexpr int kExitDone = 0;
constexpr int kExitRefused = 1;
constexpr int kExitUnreachable = 2;
constexpr int kExitWatchEnded = 3;
constexpr int kExitUsage = 64;  // sysexits' EX_USAGE: 2 already means "could not be reached"

// CLI11's PositiveNumber prints DBL_MAX as the upper bound; these say what is meant. They
// run before conversion, so they parse the text themselves and reject what does not parse.
const CLI::Validator kPositiveSeconds(
    [](std::string& text) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      return (end != text.c_str() && *end == '\0' && v > 0.0) ? std::string() : "must be a number of seconds above 0";
    },
    "SECONDS>0");
const CLI::Validator kSensorNumber(
    [](std::string& text) {
      char* end = nullptr;
      const long v = std::strtol(text.c_str(), &end, 10);
      return (end != text.c_str() && *end == '\0' && v >= 1) ? std::string() : "must be a sensor number, from 1";
    },
    ">=1");

// "1200x1400": the report's image size, each side from 200 to 10000 pixels.
const CLI::Validator kImageSize(
    [](std::string& text) {
      int w = 0;
      int h = 0;
      char tail = 0;
      const bool ok = std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) == 2 && w >= 200 && w <= 10000 && h >= 200 &&
                      h <= 10000;
      return ok ? std::string() : "must be WIDTHxHEIGHT in pixels, each from 200 to 10000";
    },
    "WxH");

// The CONFIG object, for the nodes' CAN IDs and sigmas beside their health; null when rimud
// will not give one (a health table without them beats no table).
nlohmann::json configuration_if_any(rimu::rimuctl::HealthConnection& connection) {
  namespace protocol = rimu::protocol;
  try {
    return connection.request(protocol::request_line(protocol::kRequestConfig), protocol::kClassConfig);
  } catch (const rimu::rimuctl::DaemonError&) {
    return nullptr;
  }
}

// The whole program but the last-resort catch in main.
int run(int argc, char** argv) {
  using rimu::rimuctl::HealthConnection;

  CLI::App app{"rimuctl: query and control a running rimud over its health socket"};
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 done; 1 rimud refused or reported an error (report: the replay failed); 2 rimud could not be "
      "reached or sent what rimuctl cannot read (report: rimud or gnuplot cannot be run); 3 watch ended because rimud "
      "closed the connection (a replay that ended); 64 a usage error.");
  app.fallthrough();  // global options may follow the subcommand too
  std::string socket_path = rimu::protocol::kDefaultSocketPath;
  double timeout_s = 5.0;
  app.add_option("--socket", socket_path, "rimud's health socket")->capture_default_str();
  app.add_option("--timeout", timeout_s, "seconds to wait for each reply")
      ->capture_default_str()
      ->check(kPositiveSeconds);

  bool health_json = false;
  auto* health = app.add_subcommand("health", "per-sensor health now (a table; --json for scripts)");
  health->add_flag("--json", health_json, "print the HEALTH object as JSON");

  bool watch_json = false;
  unsigned watch_epochs = 0;
  std::size_t watch_count = 0;
  auto* watch = app.add_subcommand("watch", "follow health: a line per change (and per N epochs)");
  watch->add_flag("--json", watch_json, "print each HEALTH object as JSON");
  watch->add_option("--epochs", watch_epochs, "also every Nth epoch (0: changes only)")->capture_default_str();
  watch->add_option("--count", watch_count, "stop after this many objects (0: never)")->capture_default_str();

  bool stats_json = false;
  auto* stats = app.add_subcommand("stats", "counters: frames, drops, bus, clocks, latency");
  stats->add_flag("--json", stats_json, "print the STATS object as JSON");

  bool config_json = false;
  auto* config = app.add_subcommand("config", "the configuration rimud is running with");
  config->add_flag("--json", config_json, "print the CONFIG object as JSON");

  int reset_sensor = 0;
  auto* reset = app.add_subcommand("reset", "clear the latched fault of sensor N (root or admin group)");
  reset->add_option("N", reset_sensor, "sensor number, from 1")->required()->check(kSensorNumber);

  rimu::rimuctl::FlightReportOptions report_options;
  std::string report_config;
  std::string report_size = "1200x1400";
  auto* report = app.add_subcommand(
      "report", "post-flight report of a candump log as a PNG: rimud replays it, gnuplot draws one panel per concern");
  report->add_option("LOG", report_options.log, "the candump log")->required();
  report->add_option("-o,--output", report_options.output_png, "the PNG to write")->required();
  report->add_option("-c,--config", report_config, "the configuration rimud replays with (rimud --config)");
  report->add_option("--rimud", report_options.rimud, "the rimud binary (default: beside rimuctl, else PATH)");
  report->add_option("--size", report_size, "image size in pixels")->capture_default_str()->check(kImageSize);
  report->add_flag("--keep", report_options.keep, "keep the epoch CSV and the gnuplot script beside the PNG");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // One status for every usage error instead of CLI11's 105-114; --help and --version are CLI11's 0.
    return app.exit(e) == 0 ? kExitDone : kExitUsage;
  }

  if (report->parsed()) {
    if (!report_config.empty()) report_options.config = report_config;
    (void)std::sscanf(report_size.c_str(), "%dx%d", &report_options.width_px, &report_options.height_px);
    try {
      rimu::rimuctl::make_flight_report(report_options, std::cerr);
    } catch (const rimu::rimuctl::ReportError& e) {
      std::cerr << "rimuctl report: " << e.what() << "\n";
      return e.exit_status();
    }
    return 0;
  }

  const auto timeout = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0));
  namespace protocol = rimu::protocol;
  try {
    HealthConnection connection(socket_path, timeout);
    if (health->parsed()) {
      const auto object = connection.request(protocol::request_line(protocol::kRequestHealth), protocol::kClassHealth);
      if (health_json) {
        std::cout << object.dump() << "\n";
      } else {
        std::cout << rimu::rimuctl::render_health_table(object, configuration_if_any(connection));
      }
    } else if (stats->parsed()) {
      const auto object = connection.request(protocol::request_line(protocol::kRequestStats), protocol::kClassStats);
      std::cout << (stats_json ? object.dump() + "\n" : rimu::rimuctl::render_stats(object));
    } else if (config->parsed()) {
      const auto object = connection.request(protocol::request_line(protocol::kRequestConfig), protocol::kClassConfig);
      std::cout << (config_json ? object.dump() + "\n" : rimu::rimuctl::render_config(object));
    } else if (reset->parsed()) {
      const auto object = connection.request(
          protocol::request_line(protocol::kRequestReset, "{\"sensor\":" + std::to_string(reset_sensor) + "}"),
          protocol::kClassReset);
      std::cout << connection.text_field(object, "message", "sensor " + std::to_string(reset_sensor) + " reset")
                << "\n";
    } else if (watch->parsed()) {
      const auto ack = connection.request(
          protocol::request_line(protocol::kRequestWatch,
                                 "{\"enable\":true,\"epochs\":" + std::to_string(watch_epochs) + "}"),
          protocol::kClassWatch);
      (void)ack;
      for (std::size_t seen = 0; watch_count == 0 || seen < watch_count;) {
        nlohmann::json object;
        try {
          object = connection.next_object(std::nullopt);
        } catch (const rimu::rimuctl::ConnectionClosed&) {
          std::cerr << "rimuctl: rimud at " << socket_path << " ended the watch after " << seen
                    << " HEALTH objects (it closed the connection: its replay ended, or it stopped)\n";
          return kExitWatchEnded;
        }
        const std::string cls = connection.text_field(object, protocol::kClassKey, "");
        if (cls == protocol::kClassError) {
          throw rimu::rimuctl::DaemonError(connection.text_field(object, "message", object.dump()));
        }
        if (cls != protocol::kClassHealth) continue;
        ++seen;
        std::cout << (watch_json ? object.dump() : rimu::rimuctl::render_health_line(object)) << std::endl;
      }
    }
  } catch (const rimu::rimuctl::DaemonError& e) {
    std::cerr << "rimuctl: rimud at " << socket_path << ": " << e.what() << "\n";
    return kExitRefused;
  } catch (const rimu::rimuctl::ConnectionError& e) {
    std::cerr << "rimuctl: " << e.what() << "\n";
    return kExitUnreachable;
  } catch (const nlohmann::json::exception& e) {
    // A shape of reply the checks above did not foresee: still the peer's fault, still a message.
    std::cerr << "rimuctl: rimud at " << socket_path << " sent something rimuctl cannot read: " << e.what() << "\n";
    return kExitUnreachable;
  }
  return kExitDone;
}

}  // namespace

int main(int argc, char** argv) {
  // CLI11's option setup, the io_context and the allocator can throw outside run()'s catches:
  // a message and a failure status all the same, never std::terminate.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "rimuctl: " << e.what() << "\n";
    return 2;
  }
}
