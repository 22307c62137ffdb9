// pam-controller's protocol, apart from DDS: the lineage opened and continued, then for every
// iteration: start it on the plant, answer each state sample with the law's command (in the state
// reader's callback: on_state()), watch the plant's status and silence, finish, commit the
// profile to memory, publish the metrics and the telemetry. Driven by the messages and the clock
// of a ControllerPort. A restarted controller goes on from the last committed iteration; the
// interrupted one is rerun.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "config/experiment.hpp"
#include "math/metrics.hpp"
#include "services/controller/controller_core.hpp"
#include "services/controller/controller_port.hpp"
#include "services/controller/memory_client.hpp"

namespace pam::services {

class ControllerSession {
 public:
  // A plant that neither runs nor homes for this long after a start request is a final error
  // (exit 1: the supervisor restarts the controller, which asks again).
  static constexpr double kPlantStartDeadline = 60.0;

  // `first_id`: request ids start after it (unique across restarts: the app passes the start time
  // in microseconds). controller_summary.csv goes to `run_dir`.
  ControllerSession(const config::Experiment& e, ControllerPort& port, std::string run_dir, std::uint64_t first_id);

  // The whole experiment. Exit codes: 0 done (or stopped), 1 an error a restart may mend (pamctl
  // restarts), 2 memory refused the lineage, 3 the law diverged, 4 memory cannot store (its disk
  // is full): 2, 3 and 4 are not restarted.
  static constexpr int kStoreFull = 4;
  int run();

  // One state sample of pam/<rig>/plant/loop_state, from any thread (Fast DDS's receive thread in
  // the app): answered at once with the valve command, and the telemetry row.
  void on_state(const PlantSample& s);

  // Readers of controller/telemetry to wait for (at most kListenerWait s) before the first
  // iteration: 1, the monitor; pamctl up --record adds its recorder. `participants`: whose reader
  // must be among them (pamctl: pam-monitor), so that a dashboard's reader matching first does not
  // start the run before the monitor hears it.
  static constexpr double kListenerWait = 10.0;
  void wait_for_readers(std::size_t n, std::vector<std::string> participants = {}) {
    wait_readers_ = n;
    wait_for_ = std::move(participants);
  }

  std::uint64_t dropped_states() const { return dropped_states_; }
  const ControllerCore& core() const { return core_; }

 private:
  enum class Outcome { Done, Rerun, Diverged };
  struct Loop {
    bool active = false;
    std::uint32_t k = 0;
    std::uint64_t session = 0;
    bool running = false;
    double last_state = 0.0;
    ValveCommandView last;
    bool have_last = false;
    double first_delay = -1.0;   // [s] from the arrival of the state of sample 0 to its answer; < 0: none yet
    std::uint64_t answered = 0;  // states answered in this start of the iteration
  };
  std::optional<Outcome> run_iteration(std::uint32_t k);
  bool wait_for_clear(std::uint32_t k);
  void wait_for_listeners();
  void publish_telemetry(std::uint32_t k, std::uint64_t n, const sim::ControlSample& c);
  // Iteration k's row into controller_summary.csv (before its commit: see run()), or out of it.
  void write_summary_row(std::uint32_t k);
  void drop_summary_row(std::uint32_t k);
  void publish_summary(std::uint32_t k);
  std::string first_answer_text() const;
  Outcome finish_iteration(std::uint32_t k, double t0);
  void read_summary(std::uint32_t committed);
  std::string summary_path() const { return run_dir_ + "/controller_summary.csv"; }

  config::Experiment e_;
  bool realtime_;  // plant.clock realtime: the plant's sample index is its time, and may skip
  ControllerPort& port_;
  HealthSink& health_;
  std::string run_dir_;
  RequestIds ids_;
  MemoryClient memory_;
  ControllerCore core_;
  // Telemetry's rho and varrho: their columns in the law's profile layout (-1: the law has none).
  int rho_col_, varrho_col_;
  math::IterationMetrics metrics_;
  std::vector<math::IterationMetrics> rows_;
  TelemetryBatch batch_;
  bool flat_wanted_ = false;
  std::vector<std::string> wait_for_;
  std::size_t wait_readers_ = 1;  // a reader of telemetry_sample is matched (asked at sample 0 and once per batch)
  std::uint64_t dropped_states_ = 0;
  // The per-sample path (on_state) and the main thread share loop_ and the core under mutex_.
  std::mutex mutex_;
  Loop loop_;
};

}  // namespace pam::services
