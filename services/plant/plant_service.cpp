#include "services/plant/plant_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "rig/module_safety.hpp"
#include "services/common/wire_enums.hpp"

namespace pam::services {

PlantService::PlantService(PlantBackend& backend, const config::Experiment& e, PlantPort& port, SafetyStore* store)
    : backend_(backend),
      core_(backend, e, store),
      port_(port),
      rig_(e.rig),
      clock_(e.plant_service.clock),
      period_(e.trial.period),
      realtime_(e.plant_service.realtime()),
      // 1 us bins up to 50 ms (a later command is past any watchdog); lateness from a period early.
      response_(0.0, 0.05),
      lateness_(-period_, 0.05),
      wakeup_(0.0, 0.05),
      store_(store) {
  char b[160];
  if (e.plant_service.backend == "gateway")
    std::snprintf(b, sizeof b, "both valves at %g V (gateway.safe_output %s)",
                  rig::safe_volts(e.gateway, e.plant.pam.u_o), e.gateway.safe_output.c_str());
  else
    std::snprintf(b, sizeof b, "both valves at the preload u_o = %g V", e.plant.pam.u_o);
  safe_text_ = b;
  unsecured_ = e.plant_service.backend == "gateway" && !e.security.enabled;
}

bool PlantService::open(double now) {
  try {
    backend_.open(now);
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
    port_.health().fault(0, err.what());
    return false;
  }
  spdlog::info("rig '{}', backend {}, clock {}, period {} s, watchdog {} s, {} samples per iteration", rig_,
               backend_.name(), clock_, period_, core_.deadline(), core_.samples_total());
  spdlog::info("safe output: {} (on a fault, the watchdog, ABORT, a stop and the end of each iteration)", safe_text_);
  if (unsecured_)
    spdlog::warn(
        "real valves with DDS Security off (gateway.allow_unsecured): any host that reaches the DDS ports "
        "can command them");
  if (store_) {
    const std::string why = core_.restore(store_->load());
    if (!why.empty()) {
      spdlog::error("latched from before this process: {}", why);
      port_.health().fault(core_.iteration(), "latched: " + why);
      reported_ = PlantMode::Safe;
    }
  }
  last_progress_ = now;
  publish_status();
  last_status_ = now;
  return true;
}

void PlantService::publish_status() {
  const PlantCounters& n = core_.counters();
  PlantView v;
  v.state = to_wire(core_.mode());
  v.iteration = core_.iteration();
  v.samples_done = core_.sample();
  v.samples_total = core_.samples_total();
  v.late = n.late;
  v.dropped = n.dropped;
  v.safe_events = n.safe_events;
  v.clipped = n.clipped;
  v.safe_reason = to_wire(core_.safe_reason());
  v.request_id = request_id_;
  port_.send(v);
}

void PlantService::publish_state(double now) {
  const math::PlantState x = core_.state();
  const PlantSample s{core_.iteration(),
                      core_.sample(),
                      core_.time(),
                      x.x1,
                      x.x2,
                      (core_.mode() == PlantMode::Safe ? to_wire(StateFlag::SafeOutput) : 0u) |
                          (backend_.estimates_velocity() ? to_wire(StateFlag::X2Estimated) : 0u) |
                          (core_.latched() ? to_wire(StateFlag::SensorFault) : 0u)};
  port_.send(s);
  core_.published(now);
  if (realtime_ && sent_[0].sample != core_.sample()) {
    sent_[1] = sent_[0];
    sent_[0] = Sent{core_.sample(), now, next_tick_, false};
  }
}

void PlantService::on_trial(const TrialRequest& t, double now) {
  if (t.request_id == request_id_) return;  // a repeat of the command in force
  request_id_ = t.request_id;
  if (t.action == to_wire(TrialAction::Start)) {
    homing_since_ = now;
    core_.start(t.iteration, t.seed, now, t.request_id);
    if (core_.mode() == PlantMode::Safe)
      spdlog::warn("iteration {} not started (request {}): {}", t.iteration, t.request_id, core_.reason());
    else
      spdlog::info("iteration {} started (request {})", t.iteration, t.request_id);
    publish_status();
    next_tick_ = now + period_;
    sent_[0] = sent_[1] = Sent{};
    if (core_.mode() == PlantMode::Running) publish_state(now);
    last_progress_ = now;
  } else if (t.action == to_wire(TrialAction::Abort)) {
    if (core_.mode() == PlantMode::Running || core_.mode() == PlantMode::Homing)
      core_.abort(SafeReason::Aborted, "aborted by the controller");
    publish_status();
  } else if (t.action == to_wire(TrialAction::Finish)) {
    core_.finish();
    port_.health().event(core_.iteration(), "the experiment is finished");
    publish_status();
  }
}

void PlantService::on_operator(const OperatorRequest& op, double now) {
  if (op.request_id == operator_id_ || op.action != to_wire(OperatorAction::ClearFault)) return;
  operator_id_ = op.request_id;
  if (core_.clear_fault(now)) {
    spdlog::warn("the operator cleared the latched rig fault");
    port_.health().event(core_.iteration(), "the operator cleared the latched rig fault");
    reported_ = core_.mode();
  } else if (core_.latched()) {
    spdlog::error("clear-fault: {}; the fault stays latched", core_.store_error());
    port_.health().fault(core_.iteration(), "clear-fault failed: " + core_.store_error() + "; the fault stays latched");
  } else {
    port_.health().event(core_.iteration(), "clear-fault: no latched fault");
  }
  publish_status();
}

void PlantService::on_command(const ValveCommandView& c, double now) {
  const Command cmd{c.iteration, c.sample, c.u_l, c.u_r, c.session};
  if (realtime_) {
    if (!core_.offer(cmd, now)) return;
    for (Sent& st : sent_)
      if (st.sample == c.sample && !st.answered) {  // the first answer to that state: its timing
        st.answered = true;
        response_.record(now - st.at);
        lateness_.record(now - st.due);
      }
    return;
  }
  if (core_.command(cmd, now)) {
    last_progress_ = now;
    if (core_.mode() == PlantMode::Running) publish_state(now);
  }
}

void PlantService::report(double now) {
  const PlantMode before = reported_;
  const PlantMode mode = core_.mode();
  reported_ = mode;
  if (mode == before) return;
  const std::uint32_t k = core_.iteration();
  if (mode == PlantMode::Safe) port_.health().fault(k, "iteration " + std::to_string(k) + ": " + core_.reason());
  if (before == PlantMode::Homing && mode == PlantMode::Running) {
    const math::PlantState x = core_.state();
    spdlog::info("iteration {}: homed in {:.2f} s, start state x1 = {:.4f} rad, x2 = {:.4f} rad/s", k,
                 now - homing_since_, x.x1, x.x2);
  }
  if (mode == PlantMode::Safe) spdlog::warn("iteration {}: safe output: {}", k, core_.reason());
  if (mode == PlantMode::Done) spdlog::info("iteration {} done ({} samples)", k, core_.sample());
  publish_status();
}

void PlantService::internal_fault(const char* what) noexcept {
  try {
    failed_ = true;
    core_.abort(SafeReason::RigFault, std::string("internal error in pam-plant: ") + what);
    spdlog::critical("internal error: {}: safe output, latched; pam-plant ends", what);
    report(0.0);
  } catch (...) {
    backend_.safe_output();  // whatever else failed, the valves go safe
  }
}

void PlantService::tick_due(double now) {
  try {
    tick_unguarded(now);
  } catch (const std::exception& err) {
    internal_fault(err.what());
  } catch (...) {
    internal_fault("an unknown exception");
  }
}

void PlantService::tick_unguarded(double now) {
  if (realtime_ && ticking() && now >= next_tick_) {
    const bool was_running = core_.mode() == PlantMode::Running;
    if (was_running) wakeup_.record(now - next_tick_);
    core_.tick(now);
    next_tick_ += period_;
    // After a late wake-up (a stall of this host): the periods missed are skipped, each counted as
    // a late tick, and the next tick keeps the grid. Each is an index of its own (the rig moved on
    // through it with the held command): the sample index stays the time, so what the controller
    // learns at index n is what happened at n periods. Only the state after them goes out: catching
    // up state by state would give the controller no time to answer (each tick of the burst late,
    // and the watchdog's ticks run out in one go).
    while (next_tick_ <= now) {
      next_tick_ += period_;
      if (was_running) core_.missed_period();  // (periods slept through while homing are no samples)
    }
    if (core_.mode() == PlantMode::Running && (was_running || core_.sample() == 0)) publish_state(now);
  }
  // The watchdog first, so that nothing below can delay the safe output.
  core_.watchdog(now);
  report(now);
}

void PlantService::poll(double now) {
  tick_due(now);
  try {
    if (!ticking()) backend_.idle(now);
  } catch (const std::exception& err) {
    internal_fault(err.what());
  }
  // Lockstep: a state lost on the way is sent again, so nothing stalls on one lost message.
  if (!realtime_ && core_.mode() == PlantMode::Running && now - last_progress_ > 0.1) {
    publish_state(now);
    last_progress_ = now;
    ++resent_;
  }
  if (now - last_status_ > 1.0) {
    publish_status();
    last_status_ = now;
  }
  port_.health().tick(core_.iteration());
}

double PlantService::next_wait(double now) const {
  if (realtime_ && ticking()) return std::max(0.0, next_tick_ - now);
  return 0.05;
}

void PlantService::stop() {
  if (core_.stop())
    spdlog::info("safe output written: {}", safe_text_);
  else
    spdlog::error(
        "the safe output could not be written at stop ({}): the I/O module's own watchdog is left to apply it; "
        "latched",
        safe_text_);
  if (!core_.store_error().empty()) spdlog::error("the safety record: {}", core_.store_error());
  const PlantCounters& n = core_.counters();
  if (realtime_ && (response_.count() > 0 || wakeup_.count() > 0)) {
    const auto us = [](const util::LatencyHistogram& h, double q) { return std::lround(h.quantile(q) * 1e6); };
    spdlog::info(
        "timing: command response median {} us, p99 {} us, p99.9 {} us, max {} us ({} commands); "
        "lateness median {} us, p99 {} us, p99.9 {} us, max {} us (period {} us); "
        "tick wake-up median {} us, p99 {} us, p99.9 {} us, max {} us ({} ticks); "
        "dropped {} stale, {} duplicate, {} session, {} idle, {} not finite, {} future",
        us(response_, 0.5), us(response_, 0.99), us(response_, 0.999), us(response_, 1.0), response_.count(),
        us(lateness_, 0.5), us(lateness_, 0.99), us(lateness_, 0.999), us(lateness_, 1.0), std::lround(period_ * 1e6),
        us(wakeup_, 0.5), us(wakeup_, 0.99), us(wakeup_, 0.999), us(wakeup_, 1.0), wakeup_.count(), n.dropped_stale,
        n.dropped_duplicate, n.dropped_session, n.dropped_idle, n.dropped_not_finite, n.dropped_future);
  }
  // Lockstep: a state sent again may be answered twice (both answers were on their way), the second
  // dropped as a duplicate, or as idle after the last sample; the reasons say which.
  if (!realtime_ && (n.dropped > 0 || resent_ > 0))
    spdlog::info(
        "lockstep: {} states sent again (no command within 0.1 s); dropped {} stale, {} duplicate, {} session, "
        "{} idle, {} not finite, {} future",
        resent_, n.dropped_stale, n.dropped_duplicate, n.dropped_session, n.dropped_idle, n.dropped_not_finite,
        n.dropped_future);
  spdlog::info("stopped: {} late of {} ticks, {} dropped commands, {} safe events", n.late, n.ticks, n.dropped,
               n.safe_events);
}

}  // namespace pam::services
