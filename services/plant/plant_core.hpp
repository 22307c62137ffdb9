// The plant's trial lifecycle and safety, apart from DDS: start iteration k, apply the command
// that answers the current sample (lockstep) or the latest one (realtime), drop what is for
// another iteration or sample or not finite, clamp voltages, and go safe when the watchdog trips.
// Every way out of moving (a fault, the watchdog, ABORT, FINISH, the end of a run, a stop, an
// internal error) ends in the backend's one safe output. With a SafetyStore (real valves), the
// latched faults and "armed" (the joint may move) are durable (safety_record.hpp).
#pragma once

#include <cstdint>
#include <string>

#include "math/pam_plant.hpp"
#include "services/common/wire_enums.hpp"
#include "services/plant/plant_backend.hpp"
#include "services/plant/safety_record.hpp"

namespace pam::services {

// PlantMode and SafeReason (RigFault is latched until clear_fault()) are the wire's PLANT_* and SAFE_*.

struct PlantCounters {
  std::uint64_t ticks = 0;    // realtime: periods run
  std::uint64_t late = 0;     // realtime: ticks without the command for that sample
  std::uint64_t dropped = 0;  // commands for another iteration/sample, or not finite: the sum of
  // the reasons below (the `timing:` line prints them):
  std::uint64_t dropped_idle = 0;        // arrived while not running (homing, safe, done, between iterations)
  std::uint64_t dropped_session = 0;     // for another iteration or another start of it (an old controller)
  std::uint64_t dropped_not_finite = 0;  // a voltage NaN or infinite
  std::uint64_t dropped_stale = 0;       // realtime: for a sample before the previous one (too late to use)
  std::uint64_t dropped_duplicate = 0;   // lockstep: for a sample already answered
  std::uint64_t dropped_future = 0;      // for a sample the plant has not reached
  std::uint64_t safe_events = 0;
  std::uint64_t clipped = 0;  // commands with a voltage outside [v_min, v_max] (clamped)
};

struct Command {
  std::uint32_t iteration = 0;
  std::uint64_t sample = 0;
  double u_l = 0.0;
  double u_r = 0.0;
  std::uint64_t session = 0;  // the request id of the start of this iteration
};

class PlantCore {
 public:
  // store: where latched faults and "armed" are kept durably (real valves), or nullptr (in memory).
  PlantCore(PlantBackend& backend, const config::Experiment& e, SafetyStore* store = nullptr);

  // At start-up, what the last process left in the store: "armed" latches ProcessLost, a fault
  // latches again. Returns the text of what was latched, or an empty string.
  std::string restore(const SafetyState& s);
  // Starts iteration `iteration`: homing first (at once for the simulation), then Running; only
  // commands carrying `session` are accepted until the next start. With a latched rig fault the
  // plant stays Safe and says so.
  void start(std::uint32_t iteration, std::uint64_t seed, double now, std::uint64_t session = 0);
  // An operator cleared the latched fault (pamctl clear-fault). False if none was latched, or if
  // the durable record could not be removed (store_error() says why; the fault stays latched).
  bool clear_fault(double now);
  const std::string& store_error() const noexcept { return store_error_; }
  bool latched() const noexcept { return latched_; }
  // Lockstep: applies the command if it answers the current sample; returns true if applied.
  bool command(const Command& c, double now);
  // Realtime: remembers the latest valid command; tick() applies it.
  bool offer(const Command& c, double now);
  // Realtime: one period with the held command, or one period of homing. Returns false if neither.
  bool tick(double now);
  // Realtime, Running: a period the plant skipped (it woke after the next one was due). The rig
  // moved on through it with the held command, so it is a skipped index, not a shifted one: the
  // sample advances (the simulated plant integrates that period) and no state goes out for it;
  // counted as a late tick, not as one the watchdog's count ran.
  void missed_period();
  // The state of the current sample went out at `now` (the controller can answer from now on).
  // The watchdog counts from the later of the last valid command and the first state not yet
  // answered: a plant stalled in its own I/O (a Modbus time-out) does not blame the controller.
  void published(double now) noexcept {
    if (!awaiting_) {
      awaiting_ = true;
      awaiting_since_ = now;
    }
  }
  // Trips the watchdog when no valid command came for the deadline. In realtime also only after
  // the plant itself ran that many periods (ticks) without one: a plant stalled with its host (a
  // VM's pause, a late wake-up) does not blame a controller that answered every state it saw.
  // Returns true on a trip.
  bool watchdog(double now);
  // The safe output, the reason, mode Safe; a RigFault or ProcessLost is latched (durably first).
  void abort(SafeReason reason, const std::string& why);
  // The experiment is over: the safe output, mode Finished.
  void finish();
  // pam-plant stops (SIGTERM, SIGINT): the safe output, then, if it was written and nothing is
  // latched, the durable record is removed. False if the safe output could not be written (then
  // latched durably: an operator looks before anything moves again).
  bool stop();

  PlantMode mode() const noexcept { return mode_; }
  std::uint32_t iteration() const noexcept { return iteration_; }
  std::uint64_t sample() const noexcept { return sample_; }  // the sample the plant is at
  std::uint64_t samples_total() const noexcept { return total_; }
  double time() const noexcept { return static_cast<double>(sample_) * period_; }
  math::PlantState state() const noexcept { return backend_.state(); }
  const PlantCounters& counters() const noexcept { return counters_; }
  const std::string& reason() const noexcept { return reason_; }
  SafeReason safe_reason() const noexcept { return safe_reason_; }
  double deadline() const noexcept { return deadline_; }

 private:
  bool valid(const Command& c);
  void drop(std::uint64_t PlantCounters::*reason) noexcept;  // counts a dropped command and its reason
  void apply(double u_l, double u_r, bool skipped = false);  // skipped: a period the plant slept through
  PlantBackend& backend_;
  math::ValveLimits limits_;
  double preload_;
  double period_;
  double deadline_;
  bool realtime_;
  std::uint64_t deadline_ticks_;  // realtime: the deadline in periods (at least 1)
  std::uint64_t total_;
  PlantMode mode_ = PlantMode::Idle;
  std::uint32_t iteration_ = 0;
  std::uint64_t session_ = 0;
  std::uint64_t sample_ = 0;
  double last_valid_ = 0.0;
  std::uint64_t ran_ = 0;         // ticks run (not the skipped periods): the watchdog's count
  std::uint64_t valid_tick_ = 0;  // ran_ at the last valid command
  Command held_;
  bool have_held_ = false;
  PlantCounters counters_;
  std::string reason_;
  SafeReason safe_reason_ = SafeReason::None;
  bool latched_ = false;
  bool awaiting_ = false;  // a state went out and no valid command answered it yet
  double awaiting_since_ = 0.0;
  std::string latched_reason_;
  SafeReason latched_kind_ = SafeReason::RigFault;
  SafetyStore* store_;
  std::string store_error_;
  void begin_running(double now);
  void disarm();  // the safe output is out: nothing may move, the record goes (unless latched)
};

}  // namespace pam::services
