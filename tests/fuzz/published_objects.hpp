#pragma once
// What the daemon would send a client after an epoch: the HEALTH and STATS objects must build,
// serialise, and hold only finite numbers (nlohmann-json writes NaN and infinity as null,
// which protocol.md allows for no field that is a measurement).

#include "daemon/pipeline/pipeline.hpp"

namespace rimu::fuzz {

void check_published_objects(const daemon::Pipeline& pipeline);

}  // namespace rimu::fuzz
