// pam-plant's service loop apart from DDS: the trial commands (start, abort, finish, each request
// once), the operator's clear-fault, the valve commands (lockstep: answered at once, the next state
// out; realtime: held for the next tick), the realtime ticks, idling between iterations, the
// watchdog, a lost state sent again, the status on every change and once a second, and health.
// Driven by messages and a clock (seconds, monotonic); what it says goes through a PlantPort. The
// messages are the domain's (services/common/domain.hpp): no DDS, no generated type here (pam-plant's
// app maps them with services/common/wire).
//
// Not thread-safe: pam-plant calls it under one mutex from its main thread and, in lockstep, from
// the command reader's listener.
#pragma once

#include <cstdint>
#include <string>

#include "config/experiment.hpp"
#include "services/common/domain.hpp"
#include "services/common/health_sink.hpp"
#include "services/plant/plant_backend.hpp"
#include "services/plant/plant_core.hpp"
#include "util/latency_histogram.hpp"

namespace pam::services {

// Where the plant's messages go (pam-plant: the DDS writers and HealthPublisher; tests: a record).
class PlantPort {
 public:
  virtual ~PlantPort() = default;
  // pam/<rig>/plant/loop_state (and plant/state): every sample; the tick thread's path, so the
  // port writes it into a message it keeps (no allocation).
  virtual void send(const PlantSample& s) = 0;
  virtual void send(const PlantView& s) = 0;  // pam/<rig>/trial/status
  // pam/<rig>/health: ticked on every poll (an alive message at most once a second), events, faults.
  virtual HealthSink& health() = 0;
};

class PlantService {
 public:
  // store: the durable safety record (real valves: SafetyFile in the run folder), or nullptr.
  PlantService(PlantBackend& backend, const config::Experiment& e, PlantPort& port, SafetyStore* store = nullptr);

  // Activates the backend (the gateway connects and checks the rig, the module's watchdog included),
  // says what runs and which safe output it uses, latches what the last process left in the store
  // (a fault, or "armed": the process was lost while moving), and publishes the first status. False
  // if the backend failed: a health fault went out, and the plant must not be restarted (the
  // operator fixes the wiring or the configuration).
  bool open(double now);
  // pam/<rig>/trial/command. A repeat of the request in force is ignored.
  void on_trial(const TrialRequest& t, double now);
  // pam/<rig>/operator/command: clear-fault, each request id once.
  void on_operator(const OperatorRequest& op, double now);
  // pam/<rig>/valve/command. Lockstep: applied if it answers the current sample, and the next state
  // goes out at once (from the reader's listener: one thread wake-up per hop). Realtime: held for
  // the next tick (the gateway's setpoints go out at once).
  void on_command(const ValveCommandView& c, double now);
  // After a batch of messages: a change of mode since the last report is logged and published (a
  // safe output also as a health fault). poll() ends with it; the listener calls it after its batch.
  void report(double now);
  // The main thread, after taking the trial, operator and (realtime) valve commands: the realtime
  // tick when due (tick_due()), idle between iterations, the watchdog, report(), a lost lockstep
  // state sent again after 0.1 s, the status once a second, health.
  void poll(double now);
  // Realtime, pam-plant's tick thread (woken at next_tick()): the tick when due, the watchdog and
  // report(). Allocates nothing and logs nothing while running (PlantServiceRealtime.* proves it);
  // a change of mode (rare: safe, done) is reported from here.
  void tick_due(double now);
  // Realtime: when the next tick is due (monotonic seconds), or a negative value when not ticking.
  double next_tick() const noexcept { return realtime_ && ticking() ? next_tick_ : -1.0; }
  // Realtime timing since open(): the command's response time (its state out -> the command in),
  // its lateness (the command in -> the tick it was due for; negative = in time) and the tick's
  // wake-up delay (the tick thread's own lateness: the machine's floor, as cyclictest measures it).
  const util::LatencyHistogram& response() const noexcept { return response_; }
  const util::LatencyHistogram& lateness() const noexcept { return lateness_; }
  const util::LatencyHistogram& wakeup() const noexcept { return wakeup_; }
  // How long the main thread may wait for messages before the next poll: until the next tick when
  // ticking in realtime, else 50 ms (the backends' idle and the watchdog need no finer).
  double next_wait(double now) const;
  // The safe output ("safe output written" in the log, or an error), and the final line of the log.
  void stop();
  // An exception escaped the loop (tick_due() and poll() catch it): the safe output, a latched
  // fault with the exception's text, and pam-plant should end (exit 1; restarted, still latched).
  void internal_fault(const char* what) noexcept;
  bool failed() const noexcept { return failed_; }

  bool lockstep() const noexcept { return !realtime_; }
  const PlantCore& core() const noexcept { return core_; }

 private:
  bool ticking() const noexcept { return core_.mode() == PlantMode::Running || core_.mode() == PlantMode::Homing; }
  void publish_state(double now);
  void publish_status();

  PlantBackend& backend_;
  PlantCore core_;
  PlantPort& port_;
  std::string rig_;
  std::string clock_;
  double period_;
  bool realtime_;
  PlantMode reported_ = PlantMode::Idle;  // the mode at the last report()
  std::uint64_t request_id_ = 0;          // the trial command in force
  std::uint64_t operator_id_ = 0;         // the last operator command acted on
  double homing_since_ = 0.0;
  double last_progress_ = 0.0;  // lockstep: the last state that went out or was answered
  std::uint64_t resent_ = 0;    // lockstep: states sent again after 0.1 s without a command
  double last_status_ = 0.0;
  double next_tick_ = 0.0;  // realtime
  // Realtime: the last two states out (the current sample's and the one before), for the timing.
  struct Sent {
    std::uint64_t sample = ~std::uint64_t{0};
    double at = 0.0;   // when it went out
    double due = 0.0;  // the tick its command is due for
    bool answered = false;
  };
  Sent sent_[2];
  util::LatencyHistogram response_;
  util::LatencyHistogram lateness_;
  util::LatencyHistogram wakeup_;
  void tick_unguarded(double now);
  SafetyStore* store_;
  std::string safe_text_;  // "both valves at 0 V (gateway.safe_output vent)"
  bool failed_ = false;
  bool unsecured_ = false;  // real valves with security.enabled false
};

}  // namespace pam::services
