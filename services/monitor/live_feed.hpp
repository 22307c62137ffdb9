// What the live page shows, apart from DDS and HTTP: the decimated rows of the current iteration,
// the metrics of every iteration (the paper's Fig. 7), the state of each service and of the store,
// and the JSON updates sent to each browser.
//
// Two sides share one mutex. The producer is the monitor's DDS loop: add() keeps one sample in
// `stride` (Decimator) and takes the mutex only for a kept sample (to append one row), the last
// sample of an iteration or a new iteration; the status calls take it to copy a few fields. The consumers are the HTTP
// threads: update() copies what a client has not seen under the mutex (at most one iteration of rows) and builds the
// JSON after releasing it. The producer never waits for a client: nothing it does depends on how many clients there
// are, how fast they read, or whether they are still there.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "math/metrics.hpp"
#include "services/common/domain.hpp"
#include "services/common/wire_enums.hpp"
#include "services/monitor/decimator.hpp"
#include "services/monitor/json_writer.hpp"
#include "services/monitor/monitor_core.hpp"

namespace pam::services {

struct LiveSettings {
  std::string rig = "sim_rig";
  std::string law = "blf";
  double period = 1e-4;              // Ts [s]
  std::uint64_t samples = 70000;     // per iteration
  std::uint32_t iterations = 15;     // in the experiment
  double b_s = 0.25;                 // the band on |s_phi| [rad/s]
  double settle_time = 2.0;          // max |e1| is also given for t >= this [s]
  std::uint64_t points = 500;        // at most this many points per chart per iteration
  double silent_after = 3.0;         // a service without a health message for this long is not alive [s]
  std::size_t max_summaries = 5000;  // iterations kept for the per-iteration charts (the latest)
  std::size_t max_clients = 4;       // browsers streaming at once
  double rate = 20.0;                // updates per second per browser, at most
};

// One decimated sample: what the charts of the current iteration draw.
struct LiveRow {
  std::uint64_t sample = 0;
  double t = 0, x1 = 0, x1d = 0, x2 = 0, x2d = 0, e1 = 0, e2 = 0, u = 0, u_l = 0, u_r = 0, s_phi = 0;
};

// What one client has been sent; update() advances it.
struct FeedCursor {
  std::uint64_t generation = 0;    // 0: nothing sent yet
  std::uint64_t rows = 0;          // rows of that generation sent
  std::uint64_t summaries = 0;     // summaries_version_ sent
  std::uint64_t status = 0;        // status_version_ sent
  std::uint64_t progress = ~0ull;  // latest sample sent
  bool meta = false;               // the run's constants sent
  double status_at = -1e300;       // when the status was last sent [s, the caller's clock]
};

class LiveFeed {
 public:
  explicit LiveFeed(LiveSettings s);
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  // --- producer: the monitor's DDS loop
  void add(const TelemetrySample& s);
  // `recomputed`: false for a row the monitor took from the controller's report (it missed telemetry).
  void summary(const math::IterationMetrics& m, bool recomputed = true);
  void plant(const PlantView& p);
  void store(const StoreView& s);
  void health(const HealthView& h, double now);
  void monitor_counts(std::uint64_t gaps, std::uint64_t mismatches);

  // --- consumers: the HTTP threads
  // The JSON of what the client has not seen (the status at least once a second, since the
  // services' ages change), or nothing when there is nothing new. The first update of a cursor,
  // and the first after a new iteration started, has "reset": true and all rows of the iteration.
  std::optional<std::string> update(FeedCursor& c, double now) const;
  // Everything, as the first update of a new client (for /api/state).
  std::string snapshot(double now) const;
  // At most max_clients streams at once: try_join() false means refuse this one.
  bool try_join();
  void leave();
  std::size_t clients() const noexcept { return clients_.load(); }

  const LiveSettings& settings() const noexcept { return settings_; }
  const Decimator& decimator() const noexcept { return decimator_; }

 private:
  struct Summary {
    double J, max_abs_e1, e1_after_settle, rms_e1, max_abs_u, rms_u;
    bool constraint_ok, theorem_ok;
    std::uint64_t clipped;
    bool recomputed;
  };
  struct Service {
    std::uint32_t pid = 0, iteration = 0;
    double last_seen = 0;
    std::uint64_t events = 0, faults = 0;
    std::string last_event, last_fault;
  };
  // What a cursor has not seen, copied under the lock (take_delta) and written out after it.
  struct Delta {
    bool meta = false, reset = false, rows_new = false, progress_new = false, summaries_new = false, status_new = false;
    std::uint64_t generation = 0, latest_sample = 0;
    std::uint32_t iteration = 0;
    double latest_t = 0, j_so_far = 0;
    std::vector<LiveRow> rows;
    std::vector<std::pair<std::uint32_t, Summary>> summaries;
    std::map<std::string, Service> services;
    std::optional<PlantView> plant;
    std::optional<StoreView> store;
    std::uint64_t gaps = 0, mismatches = 0;
    bool any() const { return meta || rows_new || progress_new || summaries_new || status_new; }
  };
  Delta take_delta(FeedCursor& c, double now) const;
  void write_meta(JsonWriter& w) const;
  static void write_rows(JsonWriter& w, const Delta& d);
  static void write_summaries(JsonWriter& w, const Delta& d);
  void write_status(JsonWriter& w, const Delta& d, double now) const;

  const LiveSettings settings_;
  const Decimator decimator_;
  std::atomic<std::size_t> clients_{0};

  // Producer only (no lock).
  bool have_ = false;
  std::uint32_t iteration_ = 0;
  std::uint64_t last_sample_ = 0;
  double max_abs_s_phi_ = 0;

  mutable std::mutex m_;  // guards everything below
  std::uint64_t generation_ = 0;
  std::uint32_t gen_iteration_ = 0;
  std::vector<LiveRow> rows_;
  std::uint64_t latest_sample_ = 0;
  double latest_t_ = 0, iteration_max_abs_s_phi_ = 0;
  std::map<std::uint32_t, Summary> summaries_;
  std::uint64_t summaries_version_ = 0;
  std::map<std::string, Service> services_;
  std::optional<PlantView> plant_;
  std::optional<StoreView> store_;
  std::uint64_t gaps_ = 0, mismatches_ = 0;
  std::uint64_t status_version_ = 0;
};

}  // namespace pam::services
