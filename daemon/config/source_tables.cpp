// [[source]]: each source's kind and the keys that kind takes (an interface, a serial port,
// a FIFO), its name, and the nodes it lists; checked one table at a time, the cross-checks
// between sources are config_resolve.cpp's.
#include <algorithm>
#include <string>

#include "daemon/config/config_steps.hpp"
#include "drivers/transport/slcan_encoder.hpp"

namespace rimu::daemon {
namespace {

constexpr std::size_t kMaxInterfaceName = 15;  // IFNAMSIZ - 1
constexpr std::size_t kMaxSourceName = 64;

bool is_simple_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxSourceName) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == ':' || c == '/';
  });
}

bool is_interface_name(std::string_view name) {
  return name.size() <= kMaxInterfaceName &&
         std::all_of(name.begin(), name.end(), [](char ch) { return ch > ' ' && ch != '/' && ch != ':' && ch < 127; });
}

std::string last_path_part(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The keys of one source as given, before its kind's rules.
struct GivenKeys {
  bool interface = false;
  bool port = false;
  bool name = false;
  bool path = false;
};

bool read_kind(const StrictTable& t, SourceKind& kind) {
  const std::optional<std::string> text = t.string("kind");
  if (!text) return true;  // absent: socketcan (or a wrong type, already a problem)
  if (*text == "socketcan") {
    kind = SourceKind::socketcan;
  } else if (*text == "slcan") {
    kind = SourceKind::slcan;
  } else if (*text == "virtual") {
    kind = SourceKind::virtual_stream;
  } else {
    t.complain_about(*t.get("kind"), "kind", "'" + *text + "' is not a source kind (socketcan, slcan, virtual)");
    return false;
  }
  return true;
}

void complain_if_given(const StrictTable& t, std::string_view key, const std::string& message) {
  if (const toml::node* n = t.get(key)) t.complain_about(*n, key, message);
}

bool read_virtual(const StrictTable& t, const GivenKeys& given, SourceConfig& s) {
  for (const char* key : {"interface", "port", "baud", "bitrate"}) {
    complain_if_given(t, key, "is not for kind = \"virtual\" sources");
  }
  if (!given.path || s.path.empty()) {
    t.complain("path", "missing: a virtual source needs the FIFO it reads records from");
    return false;
  }
  if (!given.name) s.name = last_path_part(s.path);
  return true;
}

bool read_socketcan(const StrictTable& t, const GivenKeys& given, SourceConfig& s) {
  if (given.port) complain_if_given(t, "port", "is for kind = \"slcan\" sources");
  complain_if_given(t, "baud", "is for kind = \"slcan\" sources");
  complain_if_given(t, "bitrate",
                    "is for kind = \"slcan\" sources (a SocketCAN interface's bit rate is set with ip link)");
  if (!given.interface && given.name) s.interface = s.name;
  if (s.interface.empty()) {
    t.complain("interface", "missing: a socketcan source needs its interface (\"can0\")");
    return false;
  }
  if (!is_interface_name(s.interface)) {
    t.complain_at(t.line_of(given.interface ? "interface" : "name"), "interface",
                  "'" + s.interface + "' is not a network interface name (1 to 15 characters, no '/', ':' or spaces)");
    return false;
  }
  if (!given.name) s.name = s.interface;
  return true;
}

bool read_slcan(const StrictTable& t, const GivenKeys& given, SourceConfig& s) {
  if (given.interface) complain_if_given(t, "interface", "is for kind = \"socketcan\" sources");
  if (!given.port || s.port.empty()) {
    t.complain("port", "missing: an slcan source needs its serial port (\"/dev/ttyUSB0\")");
    return false;
  }
  assign_if(s.baud, t.integer("baud", 300, 12'000'000));
  std::int64_t bitrate = s.bitrate_bps;
  assign_if(bitrate, t.integer("bitrate", 1, 1'000'000));
  if (!drivers::slcan_bitrate_from_bps(static_cast<std::uint32_t>(bitrate))) {
    t.complain("bitrate", std::to_string(bitrate) +
                              " bit/s has no slcan code (10000, 20000, 50000, 100000, 125000, 250000, 500000, "
                              "800000, 1000000)");
  }
  s.bitrate_bps = static_cast<std::uint32_t>(bitrate);
  if (!given.name) s.name = last_path_part(s.port);
  return true;
}

// The source's kind, device and name; false when the source is unusable (a problem).
bool read_device(const StrictTable& t, SourceConfig& s) {
  if (!read_kind(t, s.kind)) return false;
  GivenKeys given;
  given.interface = assign_if(s.interface, t.string("interface"));
  given.port = assign_if(s.port, t.string("port"));
  given.name = assign_if(s.name, t.string("name"));
  given.path = assign_if(s.path, t.string("path"));
  if (given.path && s.kind != SourceKind::virtual_stream) {
    t.complain_about(*t.get("path"), "path", "is for kind = \"virtual\" sources");
  }
  const bool usable = s.kind == SourceKind::virtual_stream ? read_virtual(t, given, s)
                      : s.kind == SourceKind::socketcan    ? read_socketcan(t, given, s)
                                                           : read_slcan(t, given, s);
  if (!usable) return false;
  if (!is_simple_name(s.name)) {
    t.complain("name", "'" + s.name + "' is not usable as a source name (1 to 64 of A-Z a-z 0-9 _ - . : /)");
    return false;
  }
  return true;
}

// nodes = [...]: each a node number, none twice. False when a problem was found.
bool read_source_nodes(const StrictTable& t, const DaemonConfig& c, SourceEntry& e) {
  const toml::node* n = t.get("nodes");
  if (n == nullptr) return true;
  e.nodes_line = n->source().begin.line;
  const auto* a = n->as_array();
  if (a == nullptr) {
    t.complain_about(*n, "nodes", t.dialect().wrong_type("an array of node numbers", n->type()));
    return false;
  }
  std::vector<int>& nodes = e.config.nodes;
  bool ok = true;
  for (std::size_t j = 0; j < a->size(); ++j) {
    const toml::node& value = *a->get(j);
    const std::optional<std::int64_t> k = t.integer_value(value, indexed("nodes", j), 1, c.node_count);
    if (!k) {
      ok = false;
    } else if (std::find(nodes.begin(), nodes.end(), *k) != nodes.end()) {
      t.complain_about(value, indexed("nodes", j), "node " + std::to_string(*k) + " is listed twice");
      ok = false;
    } else {
      nodes.push_back(static_cast<int>(*k));
    }
  }
  if (!ok) return false;
  std::sort(nodes.begin(), nodes.end());
  e.has_nodes = true;
  return true;
}

}  // namespace

std::vector<SourceEntry> read_sources(const StrictTable& root, const DaemonConfig& c) {
  std::vector<SourceEntry> entries;
  for (const StrictTable& t : child_tables(root, "source")) {
    t.allow_only({"name", "kind", "interface", "port", "baud", "bitrate", "path", "nodes"});
    SourceEntry e;
    e.line = t.line();
    if (!read_device(t, e.config) || !read_source_nodes(t, c, e)) continue;
    entries.push_back(std::move(e));
  }
  return entries;
}

}  // namespace rimu::daemon
