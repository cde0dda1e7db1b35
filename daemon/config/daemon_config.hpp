#pragma once
// rimud's effective configuration: what `rimud --config FILE` runs with, after every default
// (docs/configuration.md lists them) has been filled in and every node resolved. A plain
// value type; config_loader.hpp builds it from TOML, config_render.hpp prints it back.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/protocol/health_protocol.hpp"
#include "drivers/alignment/aligner_config.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "fdi/extended_parity_space.hpp"
#include "fdi/geometry.hpp"
#include "fdi/health/health_engine.hpp"

namespace rimu::daemon {

// Defaults, with their units beside them. The sensor-node ones come from protocol.md.
inline constexpr int kDefaultNodeCount = drivers::NodeIdMap::kDefaultNodeCount;
inline constexpr double kDefaultSampleRate_hz = drivers::alignment::kDefaultSampleRate_hz;
inline constexpr std::int64_t kDefaultLatencyBudget_us = drivers::alignment::kDefaultLatencyBudget_ns / 1000;
inline constexpr int kDefaultStaleAfter_periods = drivers::alignment::kDefaultStaleAfter_periods;
inline constexpr std::uint32_t kDefaultCanBaseId = drivers::NodeIdMap::kDefaultBase;
inline constexpr double kDefaultConeHalfAngle_deg = fdi::Geometry::kPaperConeHalfAngleDeg;
inline constexpr double kDefaultSigma_mps2 = 0.01;  // the seed paper's sensor noise
inline constexpr const char* kDefaultSourceName = "can0";
inline constexpr int kDefaultSerialBaud = 115200;                     // protocol.md: 115200 8N1
inline constexpr std::uint32_t kDefaultSlcanBitrate_bps = 1'000'000;  // protocol.md: S8
inline constexpr const char* kDefaultSocketPath = protocol::kDefaultSocketPath;
inline constexpr unsigned kDefaultSocketMode = 0660;
inline constexpr std::size_t kDefaultMaxClients = 256;
// No lockout (issue 17): one user may hold an eighth of the slots, eight are kept for root and
// the admin groups, and a client that neither watches nor asks anything for a minute goes.
inline constexpr std::size_t kDefaultMaxClientsPerUser = 32;
inline constexpr std::size_t kDefaultAdminReserve = 8;
inline constexpr std::int64_t kDefaultIdleTimeout_s = 60;
inline constexpr std::int64_t kMaxIdleTimeout_s = 86400;
inline constexpr const char* kDefaultFramesPath = "/var/lib/rimud/frames.log";
inline constexpr const char* kDefaultJournalPath = "/var/lib/rimud/health.jsonl";
inline constexpr std::uint64_t kDefaultFramesMaxBytes = 64ULL << 20;
inline constexpr int kDefaultFramesKeep = 4;
// protocol of the recorder: a crash loses at most the last second.
inline constexpr std::int64_t kDefaultFlushInterval_ms = 1000;
inline constexpr std::int64_t kMaxFlushInterval_ms = 1000;

// virtual_stream: VirtualRecords (replay/virtual_source.hpp) read from a FIFO;
// for tests and for measuring the live path without CAN hardware.
enum class SourceKind : std::uint8_t { socketcan, slcan, virtual_stream };
const char* to_string(SourceKind kind);

struct SourceConfig {
  std::string name;  // STATS, HEALTH "bus", and the recorder's interface column
  SourceKind kind = SourceKind::socketcan;
  std::string interface;                                 // socketcan: "can0"
  std::string port;                                      // slcan: "/dev/ttyUSB0"
  int baud = kDefaultSerialBaud;                         // slcan
  std::uint32_t bitrate_bps = kDefaultSlcanBitrate_bps;  // slcan: the CAN bit rate it is set to
  std::string path;                                      // virtual: the FIFO of VirtualRecords
  std::vector<int> nodes;                                // 1-based nodes it carries, ascending
};

// One sensor node, fully resolved.
struct NodeConfig {
  int id = 0;                    // 1-based node number k
  std::uint32_t can_id = 0;      // 11-bit identifier
  std::array<double, 3> axis{};  // unit sensitive axis in the body frame
  bool axis_configured = false;  // false: the cone's axis
  double sigma_mps2 = kDefaultSigma_mps2;
  std::string source;  // name of the source that carries it
};

struct SocketConfig {
  bool enabled = true;  // live mode; a replay serves a socket only with --socket
  std::string path = kDefaultSocketPath;
  unsigned mode = kDefaultSocketMode;
  std::string group;           // empty: the process's group
  std::uint16_t tcp_port = 0;  // 0: no TCP listener (loopback only when set)
  std::vector<std::string> admin_groups;
  std::size_t max_clients = kDefaultMaxClients;
  std::size_t max_clients_per_user = kDefaultMaxClientsPerUser;
  std::size_t admin_reserve = kDefaultAdminReserve;
  std::int64_t idle_timeout_s = kDefaultIdleTimeout_s;
};

// The Prometheus / OpenMetrics endpoint (docs/daemon.md, "Metrics"): off unless a loopback
// address is configured, since it has no authentication.
struct MetricsConfig {
  std::string listen;      // "127.0.0.1:9464" or "[::1]:9464" as configured; empty: no endpoint
  std::string address;     // the host part, without brackets
  std::uint16_t port = 0;  // 0: the kernel picks one (tests); rimud logs the bound port
  bool enabled() const { return !listen.empty(); }
};

struct RecorderConfig {
  bool enabled = false;
  std::string frames_path = kDefaultFramesPath;             // empty: no frame log
  std::uint64_t frames_max_bytes = kDefaultFramesMaxBytes;  // rotate past this size
  int frames_keep = kDefaultFramesKeep;                     // rotated files kept: path.1 .. path.N
  std::string journal_path = kDefaultJournalPath;           // empty: no health journal
  std::int64_t flush_interval_ms = kDefaultFlushInterval_ms;
};

struct DaemonConfig {
  std::string origin = "<defaults>";  // the file it came from, for messages

  int node_count = kDefaultNodeCount;
  double sample_rate_hz = kDefaultSampleRate_hz;
  double epoch_rate_hz = kDefaultSampleRate_hz;  // defaults to sample_rate_hz
  std::int64_t latency_budget_us = kDefaultLatencyBudget_us;
  int stale_after_periods = kDefaultStaleAfter_periods;

  std::uint32_t can_base_id = kDefaultCanBaseId;
  double cone_half_angle_deg = kDefaultConeHalfAngle_deg;
  double sigma_mps2 = kDefaultSigma_mps2;  // nodes without their own sigma

  fdi::HealthEngineSettings fdi;

  std::vector<SourceConfig> sources;  // at least one
  std::vector<NodeConfig> nodes;      // exactly node_count, nodes[k-1] is node k

  SocketConfig socket;
  RecorderConfig recorder;
  MetricsConfig metrics;
  std::string user;  // drop privileges to this user when started as root

  // Everything derived from the above, for the layers that run it.
  drivers::alignment::AlignerConfig aligner_config() const;
  drivers::NodeIdMap node_id_map() const;
  fdi::Geometry geometry() const;
  fdi::NoiseModel noise_model() const;
  // The source each node is read from (the router's view).
  std::vector<std::string> source_of_node() const;
  std::vector<std::string> source_names() const;
};

}  // namespace rimu::daemon
