#include "services/plant/plant_core.hpp"

#include <algorithm>
#include <cmath>

#include "math/saturation.hpp"

namespace pam::services {

PlantCore::PlantCore(PlantBackend& backend, const config::Experiment& e, SafetyStore* store)
    : backend_(backend),
      limits_(e.plant.valves),
      preload_(e.plant.pam.u_o),
      period_(e.trial.period),
      deadline_(e.plant_service.watchdog_deadline(e.trial.period)),
      realtime_(e.plant_service.realtime()),
      deadline_ticks_(std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::floor(deadline_ / period_ + 1e-9)))),
      total_(e.trial.samples()),
      store_(store) {}

std::string PlantCore::restore(const SafetyState& s) {
  if (s.kind == SafetyState::Kind::Clear) return {};
  SafeReason kind = SafeReason::RigFault;
  std::string why = s.text;
  if (s.kind == SafetyState::Kind::Armed) {
    kind = SafeReason::ProcessLost;
    why = "plant process lost: the last pam-plant ended without a clean stop while iteration " +
          std::to_string(s.iteration) +
          " was homing or running (kill -9, a crash, a liveness kill, a power cut); the I/O module's own watchdog "
          "(gateway.module_watchdog) was to apply the safe values. Inspect the rig, then pamctl clear-fault";
  } else if (s.reason == to_wire(SafeReason::ProcessLost)) {
    kind = SafeReason::ProcessLost;
  }
  if (s.kind == SafetyState::Kind::Armed) iteration_ = s.iteration;
  abort(kind, why);  // the record now holds the fault
  return why;
}
void PlantCore::start(std::uint32_t iteration, std::uint64_t seed, double now, std::uint64_t session) {
  iteration_ = iteration;
  session_ = session;
  sample_ = 0;
  last_valid_ = now;
  have_held_ = false;
  if (latched_) {  // nothing moves until an operator has looked at the rig
    mode_ = PlantMode::Safe;
    safe_reason_ = latched_kind_;
    reason_ = latched_reason_ + " (latched: clear it with pamctl clear-fault)";
    backend_.safe_output();
    return;
  }
  reason_.clear();
  safe_reason_ = SafeReason::None;
  // Real valves: "the joint may move" is on disk before it does.
  // A record that cannot be made is latched like a rig fault (the operator fixes the disk, then
  // clear-fault), so that the controller waits for a clear it can get.
  if (store_ && !store_->arm(iteration)) {
    abort(SafeReason::RigFault, "cannot record that the rig moves (" + store_->error() + "): not moving");
    return;
  }
  backend_.reset(seed, iteration);
  mode_ = PlantMode::Homing;
  tick(now);
}

void PlantCore::begin_running(double now) {
  backend_.begin_run(now);
  sample_ = 0;
  last_valid_ = now;
  valid_tick_ = ran_;
  awaiting_ = false;
  mode_ = PlantMode::Running;
  if (!backend_.state_ok()) abort(SafeReason::StateFault, "the start state is not valid");
}

bool PlantCore::clear_fault(double now) {
  if (!latched_) return false;
  if (store_ && !store_->clear()) {
    store_error_ = store_->error();
    return false;
  }
  backend_.clear_fault(now);
  latched_ = false;
  latched_reason_.clear();
  reason_.clear();
  safe_reason_ = SafeReason::None;
  if (mode_ == PlantMode::Safe) mode_ = PlantMode::Idle;
  return true;
}

void PlantCore::drop(std::uint64_t PlantCounters::*reason) noexcept {
  ++counters_.dropped;
  ++(counters_.*reason);
}

bool PlantCore::valid(const Command& c) {
  if (c.session != session_ || c.iteration != iteration_) {
    drop(&PlantCounters::dropped_session);
    return false;
  }
  if (!std::isfinite(c.u_l) || !std::isfinite(c.u_r)) {
    drop(&PlantCounters::dropped_not_finite);
    return false;
  }
  return true;
}

void PlantCore::apply(double u_l, double u_r, bool skipped) {
  // Voltages are clamped to the valves' range here too, whatever the sender did.
  const math::ValveVoltages v = math::clamp_valves(u_l, u_r, limits_, preload_);
  if (v.clipped && !skipped) ++counters_.clipped;
  if (skipped)
    backend_.skip(v.u_l, v.u_r, period_, sample_);
  else
    backend_.apply(v.u_l, v.u_r, period_, sample_);
  ++sample_;
  if (const std::string* f = backend_.rig_fault()) {
    abort(SafeReason::RigFault, "sample " + std::to_string(sample_) + ": " + *f);
  } else if (!backend_.state_ok()) {
    abort(SafeReason::StateFault,
          "the state left the plant's limits at sample " + std::to_string(sample_) + " (diverged or sensor fault)");
  } else if (sample_ == total_) {
    mode_ = PlantMode::Done;
    disarm();
  }
}

bool PlantCore::command(const Command& c, double now) {
  if (mode_ != PlantMode::Running) {
    drop(&PlantCounters::dropped_idle);
    return false;
  }
  if (!valid(c)) return false;
  if (c.sample != sample_) {  // a duplicate or a command for another sample
    drop(c.sample < sample_ ? &PlantCounters::dropped_duplicate : &PlantCounters::dropped_future);
    return false;
  }
  last_valid_ = now;
  valid_tick_ = ran_;
  awaiting_ = false;
  apply(c.u_l, c.u_r);
  return true;
}

bool PlantCore::offer(const Command& c, double now) {
  if (mode_ != PlantMode::Running) {
    drop(&PlantCounters::dropped_idle);
    return false;
  }
  if (!valid(c)) return false;
  if (c.sample + 1 < sample_ || c.sample > sample_) {  // stale or from the future
    drop(c.sample > sample_ ? &PlantCounters::dropped_future : &PlantCounters::dropped_stale);
    return false;
  }
  held_ = c;
  have_held_ = true;
  last_valid_ = now;
  valid_tick_ = ran_;
  awaiting_ = false;
  if (c.sample == sample_ && backend_.outputs_on_arrival()) {  // real valves: out now, not at the next tick
    const math::ValveVoltages v = math::clamp_valves(c.u_l, c.u_r, limits_, preload_);
    backend_.output(v.u_l, v.u_r);
  }
  return true;
}

bool PlantCore::tick(double now) {
  if (mode_ == PlantMode::Homing) {
    switch (backend_.home(now)) {
      case HomeResult::Ready: begin_running(now); break;
      case HomeResult::Moving: break;
      case HomeResult::Failed: {
        const std::string* f = backend_.rig_fault();
        abort(SafeReason::RigFault, f ? *f : std::string("homing failed"));
        break;
      }
    }
    return true;
  }
  if (mode_ != PlantMode::Running) return false;
  ++counters_.ticks;
  ++ran_;
  if (!have_held_ || held_.sample != sample_) ++counters_.late;
  if (have_held_)
    apply(held_.u_l, held_.u_r);
  else
    apply(preload_, preload_);
  return true;
}

void PlantCore::missed_period() {
  if (mode_ != PlantMode::Running) return;
  ++counters_.ticks;
  ++counters_.late;
  if (have_held_)
    apply(held_.u_l, held_.u_r, true);
  else
    apply(preload_, preload_, true);
}

bool PlantCore::watchdog(double now) {
  const double since = awaiting_ ? std::max(last_valid_, awaiting_since_) : last_valid_;
  if (mode_ != PlantMode::Running || now - since <= deadline_) return false;
  if (realtime_ && ran_ - valid_tick_ < deadline_ticks_) return false;
  abort(SafeReason::Watchdog, "no valid command for " + std::to_string(now - since) + " s (deadline " +
                                  std::to_string(deadline_) + " s) at sample " + std::to_string(sample_) + " of " +
                                  std::to_string(total_) + ": safe output");
  return true;
}

void PlantCore::abort(SafeReason reason, const std::string& why) {
  safe_reason_ = reason;
  ++counters_.safe_events;
  reason_ = why;
  mode_ = PlantMode::Safe;
  if (latches(reason)) {
    backend_.safe_output();
    latched_ = true;
    latched_reason_ = why;
    latched_kind_ = reason;
    // On disk before anyone hears of it. If that fails it stays latched in this process.
    if (store_ && !store_->latch(to_wire(reason), why)) reason_ += " (not recorded durably: " + store_->error() + ")";
  } else {
    disarm();
  }
}

void PlantCore::disarm() {
  backend_.safe_output();
  if (store_ && !latched_ && !store_->clear()) store_error_ = store_->error();
}

void PlantCore::finish() {
  mode_ = PlantMode::Finished;
  disarm();
}

bool PlantCore::stop() {
  // Nothing moves after this: a command still on its way (the controller has not heard of the stop)
  // is dropped, not written after the safe output.
  if (mode_ == PlantMode::Running || mode_ == PlantMode::Homing) mode_ = PlantMode::Finished;
  if (backend_.safe_output()) {
    if (store_ && !latched_ && !store_->clear()) store_error_ = store_->error();
    return true;
  }
  if (!latched_) {
    latched_ = true;
    latched_kind_ = SafeReason::RigFault;
    latched_reason_ =
        "the safe output could not be written when pam-plant stopped: check the valves and the I/O module";
    if (store_) store_->latch(to_wire(SafeReason::RigFault), latched_reason_);
  }
  return false;
}

}  // namespace pam::services
