#pragma once
// The HEALTH and STATS objects of docs/protocol.md, built from the pipeline's state
// (docs/daemon.md lists every field). Built only when something asks: on a health change,
// for a watcher, or for a request; never per frame.

#include <nlohmann/json.hpp>

#include "daemon/pipeline/pipeline.hpp"

namespace rimu::daemon {

// {"class":"HEALTH","time":..., "epoch":N, "detector":..., "method":..., "sensors":[...], "fault":{...},
//  "specific_force":[x,y,z]|null, "bus":{...}}. Before the first epoch every sensor is
// "settling"/"not_judged" (capability "settling") and time is null: nothing is judged yet.
nlohmann::json health_object(const Pipeline& pipeline);

// {"class":"STATS", "time":..., "epochs":..., "frames":{...}, "drops":{...}, "bus":[...],
//  "nodes":[...], "missing":..., "latency":{...}}.
nlohmann::json stats_object(const Pipeline& pipeline);

}  // namespace rimu::daemon
