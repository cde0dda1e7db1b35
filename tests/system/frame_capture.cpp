// rimu-frame-capture: the system test's window onto the transport. It opens the real frame
// sources (SocketCAN on a kernel CAN interface, slcan on a real UART) exactly as the daemon
// will, and writes every frame they deliver as a candump -l line, so a guest step can
// compare what our driver saw with what can-utils saw on the same bus. State changes and the
// final counters go to an events stream in key=value lines that shell steps can grep. With
// --samples, every frame also goes through the protocol's SampleDecoder, so a step can check
// the decoded values of frames that crossed a real kernel against independently made ones.
//
// Exit status: 0 when --frames were captured (or, without --frames, when --seconds ran out
// or a signal arrived), 3 when --seconds ran out before --frames, 2 for bad arguments or an
// unwritable output.

#include <CLI/CLI.hpp>

#include "drivers/transport/asio.hpp"
#include <boost/asio/signal_set.hpp>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "drivers/transport/sample_codec.hpp"
#include "drivers/transport/serial_slcan_source.hpp"
#include "drivers/transport/socketcan_source.hpp"
#include "replay/candump/candump_writer.hpp"

namespace {

using rimu::drivers::FrameSource;
using rimu::drivers::ReceivedFrame;
using rimu::drivers::SourceStatus;

constexpr int kExitCaptured = 0;
constexpr int kExitUsage = 2;
constexpr int kExitShort = 3;

struct CaptureOptions {
  std::vector<std::string> socketcan_interfaces;
  std::vector<std::string> serial_ports;
  int baud = 115200;
  std::uint64_t frames = 0;  // 0 = no count limit
  double seconds = 10.0;
  std::string output_path;   // empty = stdout
  std::string events_path;   // empty = stderr
  std::string samples_path;  // empty = do not decode
  std::int64_t retry_initial_ms = 100;
  std::int64_t retry_max_ms = 1000;  // short, so a test sees an interface come back quickly
};

std::string realtime_text() {
  struct timespec ts {};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  char text[32];
  std::snprintf(text, sizeof text, "%lld.%06ld", static_cast<long long>(ts.tv_sec), ts.tv_nsec / 1000);
  return text;
}

// A serial port's candump interface name: its basename ("/dev/ttyS1" -> "ttyS1"), since a
// log's interface field is one token.
std::string log_interface_name(const std::string& source_name) {
  const auto slash = source_name.rfind('/');
  return slash == std::string::npos ? source_name : source_name.substr(slash + 1);
}

void write_sample(std::ostream& out, const std::string& source, const rimu::drivers::NodeSample& s) {
  char value[32] = "none";
  if (s.has_value) std::snprintf(value, sizeof value, "%.6f", s.specific_force_mps2);
  out << "sample source=" << source << " node=" << s.node << " force_mps2=" << value
      << " node_time_us=" << s.node_time_us << " counter=" << unsigned{s.counter} << " status=" << unsigned{s.status}
      << '\n';
}

void write_decode_counts(std::ostream& events, const std::string& source, const rimu::drivers::SampleDecoder& decoder) {
  const auto& k = decoder.counts();
  events << "decoded source=" << source << " samples=" << k.samples << " no_value=" << k.no_value
         << " reserved_bit_set=" << k.reserved_bit_set << " error_frames=" << k.error_frames
         << " fd_frames=" << k.fd_frames << " remote_frames=" << k.remote_frames
         << " extended_frames=" << k.extended_frames << " unknown_id=" << k.unknown_id
         << " wrong_length=" << k.wrong_length << " bus_error_frames=" << decoder.bus_state().error_frames << '\n';
}

void write_summary(std::ostream& events, const FrameSource& source, const rimu::drivers::SocketCanSource* socketcan,
                   const rimu::drivers::SerialSlcanSource* serial) {
  const auto& c = source.counters();
  const auto& s = source.status();
  events << "summary source=" << source.name() << " state=" << to_string(s.state) << " frames=" << c.frames
         << " bytes=" << c.bytes << " kernel_drops=" << c.kernel_drops << " malformed=" << c.malformed
         << " truncated=" << c.truncated << " opens=" << c.opens << " failures=" << c.failures;
  if (socketcan != nullptr) events << " without_kernel_time=" << socketcan->frames_without_kernel_time();
  if (serial != nullptr) {
    const auto& sl = serial->slcan_counters();
    events << " slcan_frames=" << sl.frames << " slcan_acks=" << sl.acks << " slcan_bells=" << sl.bells
           << " slcan_dropped=" << sl.dropped_total();
  }
  events << " error=" << s.error << '\n';
}

int capture(const CaptureOptions& options) {
  std::ofstream output_file;
  if (!options.output_path.empty()) {
    output_file.open(options.output_path, std::ios::out | std::ios::trunc);
    if (!output_file) {
      std::cerr << "rimu-frame-capture: cannot write " << options.output_path << '\n';
      return kExitUsage;
    }
  }
  std::ofstream events_file;
  if (!options.events_path.empty()) {
    events_file.open(options.events_path, std::ios::out | std::ios::trunc);
    if (!events_file) {
      std::cerr << "rimu-frame-capture: cannot write " << options.events_path << '\n';
      return kExitUsage;
    }
  }
  std::ostream& output = options.output_path.empty() ? std::cout : output_file;
  std::ostream& events = options.events_path.empty() ? std::cerr : events_file;
  std::ofstream samples_file;
  if (!options.samples_path.empty()) {
    samples_file.open(options.samples_path, std::ios::out | std::ios::trunc);
    if (!samples_file) {
      std::cerr << "rimu-frame-capture: cannot write " << options.samples_path << '\n';
      return kExitUsage;
    }
  }
  rimu::replay::CandumpWriter writer(output);

  boost::asio::io_context io;
  const rimu::drivers::RetryPolicy retry{options.retry_initial_ms, options.retry_max_ms};
  std::vector<std::unique_ptr<FrameSource>> sources;
  std::vector<std::string> log_names;
  std::vector<const rimu::drivers::SocketCanSource*> socketcan_of;
  std::vector<const rimu::drivers::SerialSlcanSource*> serial_of;
  for (const auto& interface : options.socketcan_interfaces) {
    rimu::drivers::SocketCanConfig config;
    config.interface = interface;
    config.retry = retry;
    auto source =
        std::make_unique<rimu::drivers::SocketCanSource>(io, config, static_cast<std::uint16_t>(sources.size()));
    socketcan_of.push_back(source.get());
    serial_of.push_back(nullptr);
    log_names.push_back(interface);
    sources.push_back(std::move(source));
  }
  for (const auto& port : options.serial_ports) {
    rimu::drivers::SerialSlcanConfig config;
    config.port = port;
    config.baud = options.baud;
    config.retry = retry;
    auto source =
        std::make_unique<rimu::drivers::SerialSlcanSource>(io, config, static_cast<std::uint16_t>(sources.size()));
    socketcan_of.push_back(nullptr);
    serial_of.push_back(source.get());
    log_names.push_back(log_interface_name(port));
    sources.push_back(std::move(source));
  }

  // One decoder per source: each bus has its own error state.
  std::vector<rimu::drivers::SampleDecoder> decoders(sources.size(),
                                                     rimu::drivers::SampleDecoder{rimu::drivers::NodeIdMap{}});
  std::uint64_t captured = 0;
  std::string end_reason = "time";
  for (auto& source : sources) {
    source->on_frame([&](const ReceivedFrame& received) {
      // io.stop() lets the current batch of a wakeup finish; what comes after the count is
      // not part of the capture.
      if (options.frames != 0 && captured >= options.frames) return;
      writer.write(received.host_time_ns, log_names.at(received.source), received.frame);
      // Steps poll the file to see progress; a frame buffered in this process is invisible.
      output.flush();
      if (samples_file.is_open()) {
        if (const auto sample = decoders.at(received.source).decode(received)) {
          write_sample(samples_file, log_names.at(received.source), *sample);
          samples_file.flush();
        }
      }
      ++captured;
      if (options.frames != 0 && captured >= options.frames) {
        end_reason = "frames";
        io.stop();
      }
    });
    source->on_status([&](const std::string& name, const SourceStatus& s) {
      events << "status time=" << realtime_text() << " source=" << name << " state=" << to_string(s.state)
             << " failures=" << s.consecutive_failures << " retry_in_ms=" << s.retry_in_ms << " error=" << s.error
             << '\n';
      events.flush();
    });
  }

  boost::asio::steady_timer deadline(io);
  deadline.expires_after(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(options.seconds)));
  deadline.async_wait([&](const boost::system::error_code& ec) {
    if (!ec) io.stop();
  });
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (ec) return;
    end_reason = "signal";
    io.stop();
  });

  for (auto& source : sources) source->start();
  io.run();

  for (std::size_t i = 0; i < sources.size(); ++i) {
    write_summary(events, *sources[i], socketcan_of[i], serial_of[i]);
    if (samples_file.is_open()) write_decode_counts(events, sources[i]->name(), decoders[i]);
  }
  for (auto& source : sources) source->stop();
  const bool short_of_frames = options.frames != 0 && captured < options.frames;
  events << "end reason=" << end_reason << " frames=" << captured << " wanted=" << options.frames
         << " complete=" << (short_of_frames ? "no" : "yes") << '\n';
  events.flush();
  output.flush();
  return short_of_frames ? kExitShort : kExitCaptured;
}

// The whole program but the last-resort catch in main.
int run(int argc, char** argv) {
  CaptureOptions options;
  CLI::App app{"Captures the frames of real SocketCAN and serial slcan sources as a candump log."};
  app.add_option("--socketcan", options.socketcan_interfaces, "SocketCAN interface to read (repeatable)");
  app.add_option("--serial", options.serial_ports, "serial slcan port to read (repeatable)");
  app.add_option("--baud", options.baud, "serial baud rate")->check(CLI::PositiveNumber);
  app.add_option("--frames", options.frames, "stop after this many frames (0 = no limit)");
  app.add_option("--seconds", options.seconds, "stop after this long")->check(CLI::PositiveNumber);
  app.add_option("--output", options.output_path, "candump log to write (default stdout)");
  app.add_option("--events", options.events_path, "status and summary lines (default stderr)");
  app.add_option("--samples", options.samples_path,
                 "decode frames as protocol samples (default node map) and write them here");
  app.add_option("--retry-initial-ms", options.retry_initial_ms, "first reopen delay")->check(CLI::PositiveNumber);
  app.add_option("--retry-max-ms", options.retry_max_ms, "longest reopen delay")->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  if (options.socketcan_interfaces.empty() && options.serial_ports.empty()) {
    std::cerr << "rimu-frame-capture: give at least one --socketcan or --serial source\n";
    return kExitUsage;
  }
  try {
    return capture(options);
  } catch (const std::exception& e) {
    std::cerr << "rimu-frame-capture: " << e.what() << '\n';
    return kExitUsage;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // CLI11's option setup and app.exit() can throw too, outside run()'s catch around capture():
  // whatever it is, a message and a failure status, not std::terminate.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "rimu-frame-capture: " << e.what() << '\n';
    return 1;
  }
}
