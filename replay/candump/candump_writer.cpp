#include "replay/candump/candump_writer.hpp"

namespace rimu::replay {

void CandumpWriter::write(std::int64_t time_ns, std::string_view interface, const CanFrame& frame) {
  line_.clear();
  append_candump_line(line_, time_ns, interface, frame, digits_);
  out_->write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++frames_;
}

void CandumpWriter::write_dropcount(std::uint32_t dropped, std::string_view interface, std::uint32_t total) {
  // candump.c: "DROPCOUNT: dropped %d CAN frame%s on '%s' socket (total drops %d)\n"
  line_ = "DROPCOUNT: dropped " + std::to_string(dropped) + " CAN frame" + (dropped > 1 ? "s" : "") + " on '" +
          std::string(interface) + "' socket (total drops " + std::to_string(total) + ")\n";
  out_->write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

}  // namespace rimu::replay
