#include "drivers/transport/frame_source.hpp"

namespace rimu::drivers {

const char* to_string(SourceState state) {
  switch (state) {
    case SourceState::stopped: return "stopped";
    case SourceState::up: return "up";
    case SourceState::retrying: return "retrying";
    case SourceState::down: return "down";
  }
  return "unknown";
}

}  // namespace rimu::drivers
