// Fuzz target: the byte stream of a serial slcan adapter (drivers/transport/slcan_parser).
// Whatever the bytes, the parser must give the same frames however the serial port happens
// to chunk them, every frame must be one slcan can carry and survive the encoder and the
// parser again, and after any garbage a '\r' must bring it back in step: the next good line
// is a frame.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "drivers/transport/slcan_encoder.hpp"
#include "drivers/transport/slcan_parser.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using rimu::drivers::CanFrame;
using rimu::drivers::SlcanCounters;
using rimu::drivers::SlcanFrame;
using rimu::drivers::SlcanParser;

bool same_counters(const SlcanCounters& a, const SlcanCounters& b) {
  return a.frames == b.frames && a.acks == b.acks && a.transmit_acks == b.transmit_acks && a.bells == b.bells &&
         a.bytes == b.bytes && a.dropped == b.dropped;
}

void check_frame(const SlcanFrame& s) {
  const CanFrame& f = s.frame;
  RIMU_FUZZ_CHECK(!f.error && !f.fd, "slcan produced an error or FD frame");
  RIMU_FUZZ_CHECK(f.length <= CanFrame::kMaxClassicData, "length %u", f.length);
  RIMU_FUZZ_CHECK(f.id <= (f.extended ? 0x1FFFFFFFU : 0x7FFU), "id %x", f.id);
  if (s.timestamp_ms) RIMU_FUZZ_CHECK(*s.timestamp_ms <= 59999, "timestamp %u", *s.timestamp_ms);
  if (f.remote) {
    for (const auto b : f.data) RIMU_FUZZ_CHECK(b == 0, "RTR frame with data");
  }
  for (std::size_t i = f.remote ? 0 : f.length; i < f.data.size(); ++i) {
    RIMU_FUZZ_CHECK(f.data[i] == 0, "data past the length");
  }

  const std::string line = rimu::drivers::encode_slcan(f, s.timestamp_ms);
  RIMU_FUZZ_CHECK(line.size() >= 2 && line.back() == '\r', "encoded line not ended by \\r");
  const auto again = rimu::drivers::parse_slcan_frame_line(std::span<const char>(line.data(), line.size() - 1));
  RIMU_FUZZ_CHECK(again && *again == s, "encode/parse round trip changed the frame: %s", line.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));

  SlcanParser whole;
  std::vector<SlcanFrame> frames;
  whole.feed(bytes, [&](const SlcanFrame& f) { frames.push_back(f); });
  RIMU_FUZZ_CHECK(whole.counters().bytes == size, "bytes counted %llu of %zu",
                  static_cast<unsigned long long>(whole.counters().bytes), size);
  RIMU_FUZZ_CHECK(whole.counters().frames == frames.size(), "frames counted");
  for (const SlcanFrame& f : frames) check_frame(f);

  // The same bytes in chunks of 1..8, sizes taken from the data itself (deterministic).
  SlcanParser chunked;
  std::size_t next = 0;
  for (std::size_t pos = 0; pos < size;) {
    const std::size_t n = std::min<std::size_t>(size - pos, 1 + data[pos] % 8);
    chunked.feed(bytes.subspan(pos, n), [&](const SlcanFrame& f) {
      RIMU_FUZZ_CHECK(next < frames.size() && f == frames[next], "chunking changed frame %zu", next);
      ++next;
    });
    pos += n;
  }
  RIMU_FUZZ_CHECK(next == frames.size(), "chunking lost frames");
  RIMU_FUZZ_CHECK(same_counters(whole.counters(), chunked.counters()), "chunking changed the counters");

  // Resynchronisation: a '\r' and then a good line give that line's frame.
  CanFrame probe;
  probe.id = 0x101;
  probe.length = 8;
  for (std::size_t i = 0; i < 8; ++i) probe.data[i] = static_cast<std::uint8_t>(0x11 * i);
  std::string tail = "\r";  // appended: GCC 12 warns falsely (-Wrestrict) on "\r" + std::string
  tail += rimu::drivers::encode_slcan(probe, std::uint16_t{1234});
  std::vector<SlcanFrame> after;
  const auto before = whole.counters();
  whole.feed(std::as_bytes(std::span<const char>(tail.data(), tail.size())),
             [&](const SlcanFrame& f) { after.push_back(f); });
  RIMU_FUZZ_CHECK(!after.empty() && after.back().frame == probe && after.back().timestamp_ms == 1234,
                  "no resynchronisation after the input (%zu frames)", after.size());
  RIMU_FUZZ_CHECK(whole.counters().frames == before.frames + after.size(), "frames after resync");
  return 0;
}
