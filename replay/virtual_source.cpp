#include "replay/virtual_source.hpp"

#include <unistd.h>

#include <cstring>
#include <string>

namespace rimu::replay {
namespace {

constexpr std::uint8_t kFlagExtended = 1;
constexpr std::uint8_t kFlagRemote = 2;
constexpr std::uint8_t kFlagError = 4;
constexpr std::uint8_t kFlagFd = 8;
constexpr std::size_t kHeaderSize = 16;

}  // namespace

VirtualRecord to_virtual_record(const drivers::CanFrame& frame, std::int64_t host_time_ns) {
  VirtualRecord r{};
  const auto t = static_cast<std::uint64_t>(host_time_ns);
  for (std::size_t i = 0; i < 8; ++i) r[i] = static_cast<std::byte>(t >> (8 * i));
  for (std::size_t i = 0; i < 4; ++i) r[8 + i] = static_cast<std::byte>(frame.id >> (8 * i));
  r[12] = static_cast<std::byte>((frame.extended ? kFlagExtended : 0) | (frame.remote ? kFlagRemote : 0) |
                                 (frame.error ? kFlagError : 0) | (frame.fd ? kFlagFd : 0));
  r[13] = static_cast<std::byte>(frame.length);
  r[14] = static_cast<std::byte>(frame.fd_flags);
  r[15] = static_cast<std::byte>(kVirtualRecordMagic);
  std::memcpy(r.data() + kHeaderSize, frame.data.data(), frame.data.size());
  return r;
}

std::optional<drivers::CanFrame> from_virtual_record(std::span<const std::byte, kVirtualRecordSize> r,
                                                     std::int64_t& host_time_ns) {
  if (static_cast<std::uint8_t>(r[15]) != kVirtualRecordMagic) return std::nullopt;
  const auto flags = static_cast<std::uint8_t>(r[12]);
  if (flags & ~(kFlagExtended | kFlagRemote | kFlagError | kFlagFd)) return std::nullopt;
  drivers::CanFrame f;
  f.extended = (flags & kFlagExtended) != 0;
  f.remote = (flags & kFlagRemote) != 0;
  f.error = (flags & kFlagError) != 0;
  f.fd = (flags & kFlagFd) != 0;
  f.length = static_cast<std::uint8_t>(r[13]);
  if (f.length > (f.fd ? drivers::CanFrame::kMaxFdData : drivers::CanFrame::kMaxClassicData)) return std::nullopt;
  f.fd_flags = static_cast<std::uint8_t>(r[14]);
  std::uint64_t t = 0;
  for (std::size_t i = 0; i < 8; ++i) t |= static_cast<std::uint64_t>(r[i]) << (8 * i);
  for (std::size_t i = 0; i < 4; ++i) f.id |= static_cast<std::uint32_t>(r[8 + i]) << (8 * i);
  std::memcpy(f.data.data(), r.data() + kHeaderSize, f.data.size());
  host_time_ns = static_cast<std::int64_t>(t);
  return f;
}

struct VirtualSource::Impl : std::enable_shared_from_this<VirtualSource::Impl> {
  Impl(boost::asio::io_context& io, VirtualSource* o) : stream(io), owner(o) {}

  boost::asio::posix::stream_descriptor stream;
  std::array<std::byte, 64 * kVirtualRecordSize> buffer{};
  std::size_t filled = 0;  // bytes of a partial record kept at the front of buffer
  VirtualSource* owner;
  bool running = false;
  bool attached = false;

  void end(const std::string& why) {
    boost::system::error_code ignored;
    stream.close(ignored);
    attached = false;
    owner->set_status(drivers::SourceStatus{drivers::SourceState::down, owner->name() + ": " + why, 0, 0});
  }

  void read_some() {
    stream.async_read_some(
        boost::asio::buffer(buffer.data() + filled, buffer.size() - filled),
        [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
          if (self->owner == nullptr || !self->running || ec == boost::asio::error::operation_aborted) {
            return;
          }
          if (ec == boost::asio::error::eof) {
            if (self->filled != 0) ++self->owner->mutable_counters().malformed;
            self->end("end of stream");
            return;
          }
          if (ec) {
            self->end("read failed: " + ec.message());
            return;
          }
          self->on_bytes(n);
        });
  }

  void on_bytes(std::size_t n) {
    owner->mutable_counters().bytes += n;
    filled += n;
    std::size_t offset = 0;
    while (filled - offset >= kVirtualRecordSize) {
      std::int64_t t = 0;
      const std::optional<drivers::CanFrame> frame = from_virtual_record(
          std::span<const std::byte, kVirtualRecordSize>(buffer.data() + offset, kVirtualRecordSize), t);
      offset += kVirtualRecordSize;
      if (!frame) {
        ++owner->mutable_counters().malformed;
        end("bad record (magic byte, flags or length) after " + std::to_string(owner->counters().frames) + " frames");
        return;
      }
      owner->deliver(drivers::ReceivedFrame{*frame, t, owner->index()});
      if (owner == nullptr || !running) return;
    }
    std::memmove(buffer.data(), buffer.data() + offset, filled - offset);
    filled -= offset;
    read_some();
  }
};

VirtualSource::VirtualSource(boost::asio::io_context& io, std::string name, std::uint16_t index)
    : drivers::FrameSource(std::move(name), index), impl_(std::make_shared<Impl>(io, this)) {}

VirtualSource::~VirtualSource() {
  drop_handlers();
  stop();
  impl_->owner = nullptr;
}

void VirtualSource::start() {
  if (impl_->running) return;
  impl_->running = true;
  ++mutable_counters().opens;
  set_status(drivers::SourceStatus{drivers::SourceState::up, {}, 0, 0});
  if (impl_->attached) impl_->read_some();
}

void VirtualSource::stop() {
  if (!impl_->running) return;
  impl_->running = false;
  boost::system::error_code ignored;
  impl_->stream.close(ignored);
  impl_->attached = false;
  set_status(drivers::SourceStatus{drivers::SourceState::stopped, {}, 0, 0});
}

void VirtualSource::inject(const drivers::CanFrame& frame, std::int64_t host_time_ns) {
  if (!impl_->running) return;
  deliver(drivers::ReceivedFrame{frame, host_time_ns, index()});
}

void VirtualSource::attach_stream(int fd) {
  boost::system::error_code ec;
  impl_->stream.close(ec);
  impl_->filled = 0;
  impl_->stream.assign(fd, ec);
  if (ec) {
    ::close(fd);
    set_status(
        drivers::SourceStatus{drivers::SourceState::down, name() + ": cannot read descriptor: " + ec.message(), 0, 0});
    return;
  }
  impl_->attached = true;
  if (impl_->running) impl_->read_some();
}

}  // namespace rimu::replay
