// pam-plant: owns the rig. Reads pam/<rig>/trial/command and pam/<rig>/valve/command; writes
// pam/<rig>/plant/state (every sample), pam/<rig>/trial/status (on change and every second) and
// pam/<rig>/health. Lockstep: one period per command answering the current sample. Realtime: a
// period per tick of the monotonic clock, holding the last command. Watchdog: no valid command
// within the deadline -> safe output (both valves at the preload), status SAFE, an event.
#include <spdlog/spdlog.h>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <chrono>
#include <functional>
#include <mutex>
#include <thread>

#include "dds/topics.hpp"
#include "pam_plantPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/plant/plant_core.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

double now_s() { return util::monotonic_seconds(); }

int run_plant(const config::Experiment& e, const ServiceOptions& o) {
  if (e.plant_service.clock == "realtime") apply_realtime_priority(e.plant_service.realtime_priority);
  bus::DdsContext ctx(o.dds, "pam-plant");
  auto state_w = ctx.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(e.rig), "per_sample");
  auto status_w = ctx.writer<msg::TrialStatusPubSubType>(bus::topic::trial_status(e.rig), "latched");
  auto command_r = ctx.reader<msg::ValveCommandPubSubType>(bus::topic::valve_command(e.rig), "per_sample",
                                            bus::Transport::UdpLoopback);
  auto trial_r = ctx.reader<msg::TrialCommandPubSubType>(bus::topic::trial_command(e.rig), "request");
  auto operator_r = ctx.reader<msg::OperatorCommandPubSubType>(bus::topic::operator_command(e.rig), "request");
  HealthPublisher health(ctx, e.rig, "plant");

  auto backend = make_backend(e);
  try {
    backend->open(now_s());
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
    health.fault(0, err.what());
    return 2;  // the operator must fix the wiring or the configuration: not restarted
  }
  if (e.plant_backend == "gateway") spdlog::info("gateway open: first angle {:.6f} rad", backend->state().x1);
  PlantCore core(*backend, e);
  const bool realtime = e.plant_service.clock == "realtime";
  spdlog::info("rig '{}', backend {}, clock {}, period {} s, watchdog {} s, {} samples per iteration", e.rig,
               backend->name(), e.plant_service.clock, e.trial.period, core.deadline(), core.samples_total());

  std::uint64_t request_id = 0;
  double homing_since = 0.0;
  auto publish_status = [&] {
    msg::TrialStatus s;
    s.request_id(request_id);
    s.state(to_wire(core.mode()));
    s.iteration(core.iteration());
    s.samples_done(core.sample());
    s.samples_total(core.samples_total());
    s.late_commands(core.counters().late);
    s.dropped_commands(core.counters().dropped);
    s.safe_events(core.counters().safe_events);
    s.valve_clipped(core.counters().clipped);
    s.safe_reason(to_wire(core.safe_reason()));
    status_w.write(s);
  };
  auto publish_state = [&] {
    const math::PlantState x = core.state();
    msg::PlantState s;
    s.iteration(core.iteration());
    s.sample(core.sample());
    s.t(core.time());
    s.x1(x.x1);
    s.x2(x.x2);
    s.flags((core.mode() == PlantMode::Safe ? msg::STATE_SAFE_OUTPUT : 0u) |
            (backend->estimates_velocity() ? msg::STATE_X2_ESTIMATED : 0u) |
            (core.latched() ? msg::STATE_SENSOR_FAULT : 0u));
    state_w.write(s);
    core.published(now_s());
  };
  auto after_change = [&](PlantMode before) {
    if (core.mode() == before) return;
    if (core.mode() == PlantMode::Safe) health.fault(core.iteration(), "iteration " + std::to_string(core.iteration()) + ": " + core.reason());
    if (before == PlantMode::Homing && core.mode() == PlantMode::Running) {
      const math::PlantState x = core.state();
      spdlog::info("iteration {}: homed in {:.2f} s, start state x1 = {:.4f} rad, x2 = {:.4f} rad/s", core.iteration(),
                   now_s() - homing_since, x.x1, x.x2);
    }
    if (core.mode() == PlantMode::Safe) spdlog::warn("iteration {}: safe output: {}", core.iteration(), core.reason());
    if (core.mode() == PlantMode::Done) spdlog::info("iteration {} done ({} samples)", core.iteration(), core.sample());
    publish_status();
  };

  // Lockstep answers each command inside the reader's listener, on Fast DDS's receive thread: one
  // thread wake-up per hop instead of two (43 vs 154 us per round trip in pam_roundtrip_bench).
  // Everything else runs on this thread; the mutex keeps the two apart.
  std::mutex mutex;
  double last_progress = now_s();
  msg::ValveCommand c;
  auto handle_commands = [&] {
    while (command_r.take(c)) {
      const Command cmd{c.iteration(), c.sample(), c.u_l(), c.u_r(), c.session()};
      const double now = now_s();
      if (!realtime) {
        if (core.command(cmd, now)) {
          last_progress = now;
          if (core.mode() == PlantMode::Running) publish_state();
        }
      } else {
        core.offer(cmd, now);
      }
    }
  };
  struct CommandListener final : bus::fdds::DataReaderListener {
    std::function<void()> on_data;
    void on_data_available(bus::fdds::DataReader*) override { on_data(); }
  } listener;
  listener.on_data = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    const PlantMode before = core.mode();
    handle_commands();
    after_change(before);
  };
  struct Detach {
    bus::DdsContext& ctx;
    bus::fdds::DataReader* reader;
    bool on;
    ~Detach() {
      if (on) ctx.listen(reader, nullptr);
    }
  } detach{ctx, command_r.get(), !realtime};
  if (!realtime) ctx.listen(command_r.get(), &listener);

  publish_status();
  double last_status = now_s();
  double next_tick = 0.0;
  msg::TrialCommand t;
  msg::OperatorCommand op;
  std::uint64_t operator_id = 0;
  auto ticking = [&] { return core.mode() == PlantMode::Running || core.mode() == PlantMode::Homing; };
  while (!g_stop) {
    double timeout = 0.05;
    if (realtime && ticking()) timeout = std::max(0.0, next_tick - now_s());
    if (timeout > 0.0) ctx.wait(timeout);
    std::lock_guard<std::mutex> lock(mutex);
    const PlantMode before = core.mode();
    while (trial_r.take(t)) {
      if (t.request_id() == request_id) continue;  // a repeat of the command in force
      request_id = t.request_id();
      if (t.action() == msg::TRIAL_START) {
        homing_since = now_s();
        core.start(t.iteration(), t.seed(), now_s(), t.request_id());
        spdlog::info("iteration {} started (request {})", t.iteration(), t.request_id());
        publish_status();
        if (core.mode() == PlantMode::Running) publish_state();
        next_tick = now_s() + e.trial.period;
        last_progress = now_s();
      } else if (t.action() == msg::TRIAL_ABORT) {
        if (core.mode() == PlantMode::Running) core.abort(SafeReason::Aborted, "aborted by the controller");
        publish_status();
      } else if (t.action() == msg::TRIAL_FINISH) {
        core.finish();
        health.event(core.iteration(), "the experiment is finished");
        publish_status();
      }
    }
    while (operator_r.take(op)) {
      if (op.request_id() == operator_id || op.action() != msg::OPERATOR_CLEAR_FAULT) continue;
      operator_id = op.request_id();
      if (core.clear_fault(now_s())) {
        spdlog::warn("the operator cleared the latched rig fault");
        health.event(core.iteration(), "the operator cleared the latched rig fault");
      } else {
        health.event(core.iteration(), "clear-fault: no latched fault");
      }
      publish_status();
    }
    // In lockstep only the listener takes commands: taking them here too, under the mutex, would
    // deadlock with a listener that holds the reader's lock and waits for the mutex.
    if (realtime) handle_commands();
    const double now = now_s();
    if (realtime && ticking() && now >= next_tick) {
      const bool was_running = core.mode() == PlantMode::Running;
      core.tick(now);
      next_tick += e.trial.period;
      if (now - next_tick > 10 * e.trial.period) next_tick = now + e.trial.period;  // after a stall: no burst
      if (core.mode() == PlantMode::Running && (was_running || core.sample() == 0)) publish_state();
    }
    if (!ticking()) backend->idle(now);
    // The watchdog first, so that nothing below can delay the safe output.
    core.watchdog(now);
    after_change(before);
    // Lockstep: a state lost on the way is sent again, so nothing stalls on one lost message.
    if (!realtime && core.mode() == PlantMode::Running && now - last_progress > 0.1) {
      publish_state();
      last_progress = now;
    }
    if (now - last_status > 1.0) {
      publish_status();
      last_status = now;
    }
    health.tick(core.iteration());
  }
  backend->safe_output();
  spdlog::info("stopped: {} late of {} ticks, {} dropped commands, {} safe events", core.counters().late,
               core.counters().ticks, core.counters().dropped, core.counters().safe_events);
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(argc, argv, "pam-plant", "the rig: simulated plant, trial lifecycle, watchdog",
                                     nullptr, pam::services::run_plant);
}
