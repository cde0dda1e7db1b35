#include "daemon/pipeline/pipeline.hpp"

#include <algorithm>
#include <exception>

#include "daemon/config/config_error.hpp"
#include "drivers/alignment/saturating_time.hpp"

namespace rimu::daemon {
namespace {

using drivers::alignment::AlignedEpoch;
using drivers::alignment::NodeEpoch;
using drivers::alignment::NodeEpochState;

// A layer that refuses a configuration the loader accepted is still a configuration error;
// name the layer as the key (there is no single line to point at).
[[noreturn]] void refuse(const DaemonConfig& c, const char* key, const std::exception& e) {
  throw ConfigError({ConfigProblem{c.origin, 0, key, e.what()}});
}

drivers::NodeIdMap make_map(const DaemonConfig& c) {
  try {
    return c.node_id_map();
  } catch (const std::exception& e) {
    refuse(c, "can", e);
  }
}

drivers::alignment::EpochAligner make_aligner(const DaemonConfig& c) {
  try {
    return drivers::alignment::EpochAligner(c.aligner_config());
  } catch (const std::exception& e) {
    refuse(c, "alignment", e);
  }
}

fdi::HealthEngine make_engine(const DaemonConfig& c) {
  try {
    return fdi::HealthEngine(c.geometry(), c.noise_model(), c.fdi);
  } catch (const std::exception& e) {
    refuse(c, "fdi", e);
  }
}

fdi::SensorReading reading_of(const NodeEpoch& n) {
  fdi::SensorReading r;
  r.flags = static_cast<std::uint8_t>(n.flags & drivers::alignment::kEpochStatusFlags);
  if ((n.flags & drivers::alignment::kEpochNoValue) != 0) r.flags |= fdi::kReadingNoMeasurement;
  switch (n.state) {
    case NodeEpochState::kFresh:
      // Until a node's clock model has settled (2 s after start or a reboot) its samples'
      // instants are uncertain by more than the interpolation can afford: at 1 kHz under
      // motion that was enough for parity to isolate a healthy node in the first epochs.
      // Such a value is not judged by FDI (the sensor is settling), not wrong.
      if ((n.flags & drivers::alignment::kEpochClockSettling) != 0) {
        r.status = fdi::ReadingStatus::settling;
      } else if (!n.has_value) {
        r.status = fdi::ReadingStatus::missing;
      } else {
        r.status = fdi::ReadingStatus::fresh;
        r.value_mps2 = n.specific_force_mps2;
        r.alignment_sigma_mps2 = n.alignment_sigma_mps2;
      }
      break;
    case NodeEpochState::kMissing: r.status = fdi::ReadingStatus::missing; break;
    case NodeEpochState::kStale:
      // Frames arrive but no clock model maps them to epochs yet: settling, not stale.
      r.status = (n.flags & drivers::alignment::kEpochClockSettling) != 0 ? fdi::ReadingStatus::settling
                                                                          : fdi::ReadingStatus::stale;
      break;
    case NodeEpochState::kInvalid: r.status = fdi::ReadingStatus::invalid; break;
  }
  return r;
}

}  // namespace

const char* to_string(BusLevel level) {
  switch (level) {
    case BusLevel::ok: return "ok";
    case BusLevel::error_warning: return "error_warning";
    case BusLevel::error_passive: return "error_passive";
    case BusLevel::bus_off: return "bus_off";
    case BusLevel::down: return "down";
  }
  return "unknown";
}

Pipeline::Pipeline(const DaemonConfig& config)
    : config_(config),
      map_(make_map(config_)),
      router_([this]() {
        try {
          return drivers::SampleRouter(map_, drivers::NodeSourceSelection{config_.source_of_node()},
                                       config_.source_names(), [this](const drivers::NodeSample& s) { on_sample(s); });
        } catch (const std::exception& e) {
          refuse(config_, "source", e);
        }
      }()),
      aligner_(make_aligner(config_)),
      engine_(make_engine(config_)),
      setup_(config_) {
  for (const SourceConfig& s : config_.sources) sources_.push_back(SourceView{s.name, {}, nullptr});
  last_bus_levels_.assign(sources_.size(), BusLevel::ok);
}

Pipeline::~Pipeline() = default;

void Pipeline::attach_source(std::uint16_t index, const drivers::FrameSource* source) {
  SourceView& v = sources_.at(index);
  v.source = source;
  if (source != nullptr) v.status = source->status();
}

void Pipeline::note_source_status(std::uint16_t index, const drivers::SourceStatus& status) {
  if (index < sources_.size()) sources_[index].status = status;
}

std::size_t Pipeline::receive(const drivers::ReceivedFrame& frame) {
  last_frame_ns_ = frame.host_time_ns;
  // A bus-off error frame followed 300 ms later by the restart: the epochs in between must
  // see the bus off, not the restarted bus.
  std::size_t emitted = advance(drivers::alignment::saturating_sub(frame.host_time_ns, 1));
  setup_.observe_frame(frame);
  router_.route(frame);
  emitted += advance(frame.host_time_ns);
  if (setup_.due(frame.host_time_ns)) check_setup(frame.host_time_ns);
  return emitted;
}

void Pipeline::check_setup(std::int64_t now_host_ns) {
  const std::size_t raised = setup_.evaluate(now_host_ns);
  if (!on_setup_) return;
  const std::vector<SetupWarning>& all = setup_.warnings();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool is_new = i >= all.size() - raised;
    if (is_new || (!setup_announced_ && all[i].since_ns == 0)) on_setup_(all[i]);
  }
  setup_announced_ = true;
}

void Pipeline::on_sample(const drivers::NodeSample& sample) { (void)aligner_.push(sample); }

std::size_t Pipeline::advance(std::int64_t now_host_ns) {
  return aligner_.poll(now_host_ns, [&](const AlignedEpoch& epoch) { process(epoch, now_host_ns); });
}

void Pipeline::process(const AlignedEpoch& epoch, std::int64_t now_host_ns) {
  const int n = engine_.sensor_count();
  for (int k = 0; k < n; ++k) {
    readings_[static_cast<std::size_t>(k)] = reading_of(epoch.nodes[static_cast<std::size_t>(k)]);
  }
  const fdi::HealthStatus& status =
      engine_.update(epoch.host_time_ns, std::span(readings_.data(), static_cast<std::size_t>(n)));
  ++epochs_;
  setup_.observe_readings(std::span(readings_.data(), static_cast<std::size_t>(n)), epoch.host_time_ns);
  alignment_wait_.record(now_host_ns - epoch.host_time_ns);
  // bus_changed() also refreshes the remembered levels, so it must run every epoch.
  const bool bus = bus_changed();
  const bool setup_changed = setup_.revision() != setup_revision_;
  setup_revision_ = setup_.revision();
  const bool changed = epochs_ == 1 || status.changed || bus || setup_changed;
  if (changed) ++changes_;
  if (on_epoch_) on_epoch_(EpochReport{epoch, status, changed});
}

std::optional<std::int64_t> Pipeline::next_deadline_ns() const { return aligner_.next_deadline_ns(); }

BusLevel Pipeline::bus_level(std::size_t i) const {
  const SourceView& v = sources_.at(i);
  if (v.source != nullptr && v.status.state != drivers::SourceState::up) return BusLevel::down;
  const drivers::BusState& b = router_.traffic().at(i).bus;
  if (b.bus_off) return BusLevel::bus_off;
  if (b.error_passive) return BusLevel::error_passive;
  if (b.error_warning) return BusLevel::error_warning;
  return BusLevel::ok;
}

BusLevel Pipeline::bus_level() const {
  BusLevel worst = BusLevel::ok;
  for (std::size_t i = 0; i < sources_.size(); ++i) worst = std::max(worst, bus_level(i));
  return worst;
}

bool Pipeline::bus_changed() {
  bool changed = false;
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    const BusLevel now = bus_level(i);
    if (now != last_bus_levels_[i]) {
      changed = true;
      last_bus_levels_[i] = now;
    }
  }
  return changed;
}

bool Pipeline::reset_sensor(int sensor_1based, std::string& message) {
  const int n = engine_.sensor_count();
  const std::string name = "sensor " + std::to_string(sensor_1based);
  if (sensor_1based < 1 || sensor_1based > n) {
    message = name + " does not exist (sensors 1 to " + std::to_string(n) + ")";
    return false;
  }
  const fdi::SensorHealth& h = engine_.status().sensors[static_cast<std::size_t>(sensor_1based - 1)];
  if (h.state != fdi::SensorState::faulty) {
    message = name + " has no latched fault (state " + std::string(fdi::to_string(h.state)) + ")";
    return false;
  }
  if (!engine_.reset(sensor_1based - 1, engine_.status().time_ns)) {
    message = name + ": the health engine refused the reset";
    return false;
  }
  message = name + " reset: faulty -> settling (judged again at its next fresh epoch)";
  return true;
}

void Pipeline::apply_health_settings(const DaemonConfig& fresh) {
  fdi::HealthEngine engine = make_engine(fresh);
  if (!engine.carry_over(engine_.status())) {
    throw ConfigError(
        {ConfigProblem{fresh.origin, 0, "imu.node_count", "a reload cannot change the number of sensors"}});
  }
  engine_ = std::move(engine);
  // Only what the engine reads; everything else is equal (the reload checked), and the router
  // and aligner built from it stay as they are.
  config_.fdi = fresh.fdi;
  config_.sigma_mps2 = fresh.sigma_mps2;
  config_.cone_half_angle_deg = fresh.cone_half_angle_deg;
  for (std::size_t i = 0; i < config_.nodes.size() && i < fresh.nodes.size(); ++i) {
    config_.nodes[i].axis = fresh.nodes[i].axis;
    config_.nodes[i].axis_configured = fresh.nodes[i].axis_configured;
    config_.nodes[i].sigma_mps2 = fresh.nodes[i].sigma_mps2;
  }
  config_.recorder = fresh.recorder;
  setup_.apply_reload(config_);
}

}  // namespace rimu::daemon
