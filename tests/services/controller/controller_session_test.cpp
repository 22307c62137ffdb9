// (Over 15 KB: the fake rig is most of it, and it serves every test here.)
// pam-controller's protocol against a fake bus: a fake plant (a PamPlant stepped by the commands
// it gets, lockstep) and a fake pam-memory (lineages, chunked transfers, commits) behind a
// ControllerPort with a fake clock. No DDS: each test runs in milliseconds.
#include "services/controller/controller_session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "io/run_files.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "services/common/profile_assembly.hpp"
#include "services/common/wire.hpp"
#include "sim/sim_runner.hpp"
#include "support/counting_alloc.hpp"
#include "support/fake_queue.hpp"
#include "support/metrics_expect.hpp"
#include "util/fnv1a.hpp"

namespace pam::services {
namespace {

config::Experiment experiment(const std::string& law = "blf", std::uint32_t iterations = 3) {
  return config::load_experiment("", {"trial.duration=0.03", "trial.period=0.0001", "law.name=" + law,
                                      "trial.iterations=" + std::to_string(iterations)});
}

class FakeRig final : public ControllerPort, public HealthSink {
 public:
  explicit FakeRig(const config::Experiment& e) : e_(e), plant_(e.plant) {}
  void attach(ControllerSession& s) { session_ = &s; }

  // --- what a test sets up
  std::uint32_t safe_once_at_sample = 0;  // > 0: the plant goes safe (safe_reason) once there
  // > 0: after answering this sample, the plant sleeps through `skip_periods` periods once (realtime:
  // it integrates them with the held command, and its next state is that many samples on).
  std::uint64_t skip_after_sample = 0;
  std::uint64_t skip_periods = 0;
  std::function<void(std::uint32_t)> on_start;  // called as the plant starts iteration k
  std::uint32_t safe_reason = msg::SAFE_WATCHDOG;
  // > 0: the plant process dies there and a new one comes back latched ("plant process lost"): it
  // knows nothing of the start, so its status carries request id 0; then after_safe as above.
  std::uint32_t plant_restarts_latched_at_sample = 0;
  // After that safe status, one of these (state, safe_reason) per wait; the rerun's start notes
  // how many were left then.
  std::deque<std::pair<std::uint32_t, std::uint32_t>> after_safe;
  std::size_t after_safe_left_at_rerun = 99;
  bool nan_state_once = false;      // one non-finite state before the first sample
  bool flagged_state_once = false;  // one state flagged STATE_SENSOR_FAULT before the first sample
  bool stray_states = false;        // states of another iteration before each iteration
  bool refuse_open = false;
  int refuse_commits = 0;
  int corrupt_downloads = 0;
  int plant_silent_iterations = 0;  // the plant never starts these many iterations
  bool memory_silent = false;       // pam-memory never answers
  int memory_lost = 0;              // the first these many memory requests are lost (not matched yet)
  std::vector<double> memory_request_times;
  std::vector<double> start_times;  // of the start requests
  bool latest_damaged = false;      // memory quarantines the latest at load and serves the one before
  bool disk_full = false;           // every commit is refused for good
  int stuck_upload_readers = 0;     // readers of memory/upload that never acknowledge
  std::map<std::uint32_t, std::vector<double>> stored;  // pam-memory's lineage: iteration -> profile
  std::function<void(std::uint32_t)> on_commit;         // called as memory takes a commit of iteration k

  // --- what a test reads
  std::vector<msg::TrialCommand> trial;
  std::vector<msg::IterationSummary> summaries;
  std::vector<msg::ControllerTelemetry> telemetry;
  std::vector<msg::TelemetrySample> flat;  // controller/telemetry_sample
  std::size_t flat_readers = 0;
  double readers_at = 0;  // from this time on, telemetry_reader_count readers
  std::size_t telemetry_reader_count = 1;
  double monitor_at = 0;  // from this time on, a reader of pam-monitor is among them
  std::vector<msg::ValveCommand> commands;
  std::vector<std::string> faults, events;
  std::vector<double> fault_times;  // the fake clock at each fault
  int downloads = 0, commits_refused = 0, memory_requests = 0;
  double clock = 0.0;
  long own_allocations_ = 0;

  // --- ControllerPort: the domain's types, through wire to the messages this fake keeps
  void send(const TrialRequest& r) override { sent(wire::to_wire(r)); }
  void send(const ValveCommandView& c) override {
    OwnAllocations own{*this};
    msg::ValveCommand m;
    wire::to_wire(c, m);
    sent(m);
  }
  void send(const TelemetryBatch& b) override {
    OwnAllocations own{*this};
    msg::ControllerTelemetry m;
    wire::to_wire(b, m);
    telemetry.push_back(m);
  }
  void send(const TelemetrySample& s) override {
    OwnAllocations own{*this};
    msg::TelemetrySample m;
    wire::to_flat(s, m);
    flat.push_back(m);
  }
  void send(const math::IterationMetrics& m) override { summaries.push_back(wire::to_wire(m)); }
  void send(const MemoryRequestView& r) override { sent(wire::to_wire(r)); }
  bool send(const Chunk& c) override {
    msg::ProfileChunk m;
    wire::to_wire(c, m);
    uploads_.push_back(m);
    return true;
  }
  bool take(PlantView& v) override {
    msg::TrialStatus m;
    if (!testing_support::take_front(statuses_, m)) return false;
    v = wire::from_wire(m);
    return true;
  }
  bool take(std::uint64_t& request_id, Reply& r) override {
    msg::MemoryReply m;
    if (!testing_support::take_front(replies_, m)) return false;
    request_id = m.request_id();
    r = wire::from_wire(m);
    return true;
  }
  bool take(Chunk& c) override {
    if (!testing_support::take_front(download_, taken_)) return false;
    c = wire::view(taken_);
    return true;
  }

  void sent(const msg::TrialCommand& m) {
    trial.push_back(m);
    if (m.action() == msg::TRIAL_START) start_times.push_back(clock);
    if (m.action() != msg::TRIAL_START || m.request_id() == running_request_) return;
    if (safe_sent_ && after_safe_left_at_rerun == 99) after_safe_left_at_rerun = after_safe.size();
    if (plant_silent_iterations > 0) {
      --plant_silent_iterations;
      return;
    }
    running_request_ = m.request_id();
    k_ = m.iteration();
    n_ = 0;
    if (on_start) on_start(k_);
    plant_.reset(m.seed(), k_);
    status(msg::PLANT_RUNNING);
    if (stray_states) pending_.push_back(state_for(k_ + 1, 0));
    if (nan_state_once) {
      msg::PlantState bad = state_for(k_, 0);
      bad.x1(std::numeric_limits<double>::quiet_NaN());
      pending_.push_back(bad);
      nan_state_once = false;
    }
    if (flagged_state_once) {
      msg::PlantState bad = state_for(k_, 0);
      bad.flags(msg::STATE_SENSOR_FAULT);
      pending_.push_back(bad);
      flagged_state_once = false;
    }
    pending_.push_back(state_for(k_, 0));
  }
  // Allocations made by this fake itself while the session's on_state runs (its records, its
  // plant's queue) are counted apart, so that on_state_allocations is the session's own.
  struct OwnAllocations {
    FakeRig& r;
    test::AllocationCounts at = test::allocation_counts();
    ~OwnAllocations() {
      const test::AllocationCounts now = test::allocation_counts();
      r.own_allocations_ += (now.news - at.news) + (now.mallocs - at.mallocs);
    }
  };
  long on_state_allocations = 0;  // in the session's on_state, all samples of all iterations
  long on_state_calls = 0;

  void sent(const msg::ValveCommand& m) {
    commands.push_back(m);
    if (m.session() != running_request_ || m.iteration() != k_ || m.sample() != n_) return;
    plant_.step(m.u_l(), m.u_r(), e_.trial.period, n_);
    ++n_;
    if (skip_after_sample > 0 && n_ == skip_after_sample + 1) {
      skip_after_sample = 0;
      for (std::uint64_t i = 0; i < skip_periods && n_ < e_.trial.samples(); ++i, ++n_)
        plant_.step(m.u_l(), m.u_r(), e_.trial.period, n_);
    }
    if (plant_restarts_latched_at_sample > 0 && n_ == plant_restarts_latched_at_sample) {
      plant_restarts_latched_at_sample = 0;
      running_request_ = 0;
      status(msg::PLANT_SAFE, msg::SAFE_PROCESS_LOST);
      safe_sent_ = true;
      return;
    }
    if (safe_once_at_sample > 0 && n_ == safe_once_at_sample) {
      safe_once_at_sample = 0;
      status(msg::PLANT_SAFE, safe_reason);
      running_request_ = 0;
      safe_sent_ = true;
      return;
    }
    if (n_ == e_.trial.samples()) {
      status(msg::PLANT_DONE);
      return;
    }
    pending_.push_back(state_for(k_, n_));
  }
  void sent(const msg::MemoryRequest& m) {
    ++memory_requests;
    memory_request_times.push_back(clock);
    if (memory_silent) return;
    if (memory_lost > 0) {
      --memory_lost;
      return;
    }
    msg::MemoryReply r;
    r.request_id(m.request_id());
    r.lineage_id(7);
    const std::uint32_t latest = stored.empty() ? 0 : stored.rbegin()->first;
    if (m.kind() == msg::MEM_OPEN) {
      r.ok(!refuse_open);
      if (refuse_open) r.error("memory: lineage refused (a test)");
      r.iteration(latest);
    } else if (m.kind() == msg::MEM_LOAD_LATEST) {
      ++downloads;
      if (latest_damaged) {  // quarantined: the one before it is served
        stored.erase(latest);
        latest_damaged = false;
      }
      serve_latest(r);
    } else if (m.kind() == msg::MEM_COMMIT) {
      if (on_commit) on_commit(m.iteration());
      ProfileAssembler a;
      a.expect(m.transfer_id(), session_->core().samples() * session_->core().width());
      for (const auto& c : uploads_) a.offer(wire::view(c));
      if (disk_full) {
        r.ok(false);
        r.fatal(true);
        r.error("store: the disk holding memory.sqlite is full (a test)");
      } else if (refuse_commits > 0) {
        --refuse_commits;
        ++commits_refused;
        r.ok(false);
        r.error("memory: refused (a test)");
      } else if (a.complete() && util::profile_checksum(a.data().data(), a.data().size()) == m.checksum()) {
        stored[m.iteration()] = a.data();
        r.ok(true);
        r.iteration(m.iteration());
      } else {
        r.ok(false);
        r.error("memory: transfer incomplete");
      }
      uploads_.clear();
    }
    replies_.push_back(r);
  }
  bool upload_acknowledged(double timeout) override {
    if (stuck_upload_readers == 0) return true;
    clock += timeout;  // a reader that never acknowledges: the wait runs out
    return false;
  }
  void wait(double seconds) override {
    // The plant answers every command at once: a whole iteration runs inside one wait.
    while (!pending_.empty()) {
      const msg::PlantState s = pending_.front();
      pending_.pop_front();
      own_allocations_ = 0;
      const test::AllocationCounts before = test::allocation_counts();
      session_->on_state(wire::from_wire(s));
      const test::AllocationCounts after = test::allocation_counts();
      on_state_allocations += (after.news - before.news) + (after.mallocs - before.mallocs) - own_allocations_;
      ++on_state_calls;
    }
    if (safe_sent_ && !after_safe.empty()) {
      status(after_safe.front().first, after_safe.front().second);
      after_safe.pop_front();
    }
    clock += seconds;
  }
  void sleep(double seconds) override { clock += seconds; }
  double now() override { return clock; }
  bool stop_requested() override { return clock > 3600.0; }  // a hang ends the test, and fails it
  std::size_t telemetry_readers() override { return clock >= readers_at ? telemetry_reader_count : 1; }
  // The first reader is a dashboard's; monitor_at on, the monitor's is matched too.
  bool telemetry_reader_of(const std::string& name) override { return name == "pam-monitor" && clock >= monitor_at; }
  std::string telemetry_reader_names() override {
    return clock >= monitor_at ? "pam-foxglove, pam-monitor" : "pam-foxglove";
  }
  std::size_t telemetry_sample_readers() override { return flat_readers; }
  std::size_t upload_readers() override { return 1 + stuck_upload_readers; }
  HealthSink& health() override { return *this; }

  // --- HealthSink
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string& text) override { events.push_back(text); }
  void fault(std::uint32_t, const std::string& text) override {
    faults.push_back(text);
    fault_times.push_back(clock);
  }

  std::vector<std::uint32_t> started() const {
    std::vector<std::uint32_t> k;
    std::uint64_t last = 0;
    for (const auto& t : trial)
      if (t.action() == msg::TRIAL_START && t.request_id() != last) {
        k.push_back(t.iteration());
        last = t.request_id();
      }
    return k;
  }
  bool finished() const { return !trial.empty() && trial.back().action() == msg::TRIAL_FINISH; }

 private:
  // The reply to a load: the latest stored profile, and its chunks on the download topic (the first
  // one damaged while corrupt_downloads lasts).
  void serve_latest(msg::MemoryReply& r) {
    const std::uint32_t latest = stored.rbegin()->first;
    const std::vector<double>& p = stored.at(latest);
    r.ok(true);
    r.iteration(latest);
    r.transfer_id(1000 + static_cast<std::uint64_t>(downloads));
    r.checksum(util::profile_checksum(p.data(), p.size()));
    for (std::size_t i = 0; i < wire::chunk_count(p.size()); ++i) {
      msg::ProfileChunk c;
      wire::fill_chunk(c, 7, latest, r.transfer_id(), p, i);
      if (corrupt_downloads > 0 && i == 0) {
        c.data()[0] += 1.0;
        --corrupt_downloads;
      }
      download_.push_back(c);
    }
  }
  msg::PlantState state_for(std::uint32_t k, std::uint64_t n) const {
    msg::PlantState s;
    s.iteration(k);
    s.sample(n);
    s.t(static_cast<double>(n) * e_.trial.period);
    s.x1(plant_.state().x1);
    s.x2(plant_.state().x2);
    return s;
  }
  void status(std::uint32_t state, std::uint32_t reason = msg::SAFE_NONE) {
    msg::TrialStatus s;
    s.request_id(running_request_);
    s.state(state);
    s.iteration(k_);
    s.samples_done(n_);
    s.samples_total(e_.trial.samples());
    s.safe_reason(reason);
    statuses_.push_back(s);
  }

  config::Experiment e_;
  math::PamPlant plant_;
  ControllerSession* session_ = nullptr;
  std::uint64_t running_request_ = 0;
  bool safe_sent_ = false;
  std::uint32_t k_ = 0;
  std::uint64_t n_ = 0;
  std::deque<msg::PlantState> pending_;
  std::deque<msg::TrialStatus> statuses_;
  std::deque<msg::MemoryReply> replies_;
  std::deque<msg::ProfileChunk> download_;
  std::vector<msg::ProfileChunk> uploads_;
  msg::ProfileChunk taken_;  // the download chunk a view was given of
};

std::string run_dir(const std::string& name) {
  const std::string d = std::string(PAM_TEST_DATA_DIR) + "/controller_session_" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// pam-sim's runner on the same experiment: the metrics and the profiles the session must reach.
struct SimRun {
  std::vector<math::IterationMetrics> metrics;
  std::vector<std::vector<double>> profiles;  // [k-1]: after iteration k
};
SimRun sim_run(const config::Experiment& e) {
  const auto law = math::make_law(e.law);
  const auto reference = config::make_reference(e);
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  const std::size_t size = e.trial.samples() * static_cast<std::size_t>(law->profile_width());
  std::vector<double> prev(size, 0.0), next(size, 0.0);
  SimRun out;
  for (std::uint32_t k = 1; k <= e.trial.iterations; ++k) {
    out.metrics.push_back(runner.run_iteration(k, prev.data(), next.data(), nullptr).metrics);
    out.profiles.push_back(next);
    prev.swap(next);
  }
  return out;
}

TEST(ControllerSession, RunsEveryIterationCommitsItAndMatchesPamSimBitForBit) {
  const config::Experiment e = experiment();
  FakeRig rig(e);
  const std::string dir = run_dir("plain");
  ControllerSession s(e, rig, dir, 100);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_TRUE(rig.finished());
  const SimRun expected = sim_run(e);
  ASSERT_EQ(rig.stored.size(), 3u);
  for (std::uint32_t k = 1; k <= 3; ++k) EXPECT_EQ(rig.stored.at(k), expected.profiles[k - 1]) << "iteration " << k;
  ASSERT_EQ(rig.summaries.size(), 3u);
  for (std::uint32_t k = 1; k <= 3; ++k) {
    math::IterationMetrics m = wire::from_wire(rig.summaries[k - 1]);
    math::IterationMetrics x = expected.metrics[k - 1];
    x.fault_samples = m.fault_samples;  // not on the wire
    testing_support::expect_same_metrics(m, x);
  }
  // controller_summary.csv: one row per committed iteration (written with 9 significant digits).
  const auto rows = io::read_summary_csv(dir + "/controller_summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2].iteration, 3u);
  EXPECT_NEAR(rows[2].J, expected.metrics[2].J, 1e-6 * expected.metrics[2].J);
  EXPECT_TRUE(rig.faults.empty()) << rig.faults.front();
  // Request ids count up from the one given.
  EXPECT_EQ(rig.trial.front().request_id(), 102u);  // 101: the lineage's open
}

// The per-sample path (on_state: the law's step, the valve command, the telemetry row, the batch
// and the flat sample) allocates nothing, over whole iterations of a run with a flat reader: the
// counting allocator (tests/support/counting_alloc.cpp) sees only this fake's own records.
TEST(ControllerSession, ThePerSamplePathAllocatesNothing) {
  const config::Experiment e = experiment("blf", 2);
  FakeRig rig(e);
  rig.flat_readers = 1;
  ControllerSession s(e, rig, run_dir("alloc"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.on_state_calls, static_cast<long>(2 * e.trial.samples()));  // it ran for real
  EXPECT_EQ(rig.flat.size(), 2 * e.trial.samples());
  EXPECT_EQ(rig.on_state_allocations, 0);
}

TEST(ControllerSession, TelemetryComesInBatchesOfAHundredWithTheLawsRhoAndVarrho) {
  const config::Experiment e = experiment("blf", 1);
  FakeRig rig(e);
  ControllerSession s(e, rig, run_dir("telemetry"), 0);
  rig.attach(s);
  ASSERT_EQ(s.run(), 0);
  ASSERT_EQ(rig.telemetry.size(), 3u);  // 300 samples
  std::uint64_t n = 0;
  for (const auto& b : rig.telemetry) {
    EXPECT_EQ(b.iteration(), 1u);
    ASSERT_EQ(b.count(), 100u);
    for (std::uint32_t i = 0; i < b.count(); ++i) EXPECT_EQ(b.rows()[i].sample(), n++);
  }
  const int rho = s.core().column("rho"), varrho = s.core().column("varrho");
  ASSERT_GE(rho, 0);
  ASSERT_GE(varrho, 0);
  const std::vector<double>& p = rig.stored.at(1);
  const std::size_t w = s.core().width();
  const msg::TelemetryRow& last = rig.telemetry.back().rows()[99];
  EXPECT_EQ(last.rho(), p[299 * w + static_cast<std::size_t>(rho)]);
  EXPECT_EQ(last.varrho(), p[299 * w + static_cast<std::size_t>(varrho)]);
  EXPECT_NE(last.rho(), 0.0);
}

TEST(ControllerSession, TheFlatSamplesAreTheBatchesRowsAndAreSentOnlyWhileSomeoneReadsThem) {
  const config::Experiment e = experiment("blf", 1);
  {
    FakeRig rig(e);  // no reader of telemetry_sample: nothing written
    ControllerSession s(e, rig, run_dir("flat_none"), 0);
    rig.attach(s);
    ASSERT_EQ(s.run(), 0);
    EXPECT_TRUE(rig.flat.empty());
  }
  FakeRig rig(e);
  rig.flat_readers = 1;
  ControllerSession s(e, rig, run_dir("flat"), 0);
  rig.attach(s);
  ASSERT_EQ(s.run(), 0);
  ASSERT_EQ(rig.flat.size(), 300u);  // every sample, from the first
  for (std::size_t n = 0; n < rig.flat.size(); ++n) {
    const msg::TelemetrySample& f = rig.flat[n];
    const msg::TelemetryRow& r = rig.telemetry[n / 100].rows()[n % 100];
    EXPECT_EQ(f.iteration(), 1u);
    EXPECT_EQ(f.sample(), r.sample());
    EXPECT_EQ(f.t(), r.t());
    EXPECT_EQ(f.x1(), r.x1());
    EXPECT_EQ(f.e1(), r.e1());
    EXPECT_EQ(f.s_phi(), r.s_phi());
    EXPECT_EQ(f.u(), r.u());
    EXPECT_EQ(f.u_r(), r.u_r());
    EXPECT_EQ(f.rho(), r.rho());
    EXPECT_EQ(f.varrho(), r.varrho());
    EXPECT_EQ(f.clipped(), r.clipped());
  }
  // And back: the flat sample is the same domain sample as the row.
  const TelemetrySample a = wire::from_flat(rig.flat[150]), b = wire::from_wire(1, rig.telemetry[1].rows()[50]);
  EXPECT_EQ(a.sample, b.sample);
  EXPECT_EQ(a.row.x2d, b.row.x2d);
  EXPECT_EQ(a.row.u1, b.row.u1);
}

// The readers waited for never come: the run starts after kListenerWait anyway (its one iteration), and
// an event says so.
void expect_starts_without(const config::Experiment& e, FakeRig& rig, const std::string& dir, std::size_t n,
                           std::vector<std::string> participants, const std::string& said) {
  ControllerSession s(e, rig, run_dir(dir), 0);
  s.wait_for_readers(n, std::move(participants));
  rig.attach(s);
  ASSERT_EQ(s.run(), 0);
  EXPECT_GE(rig.clock, ControllerSession::kListenerWait);
  EXPECT_EQ(rig.summaries.size(), 1u);
  EXPECT_TRUE(std::any_of(rig.events.begin(), rig.events.end(),
                          [&](const std::string& ev) { return ev.find(said) != std::string::npos; }))
      << "no event says: " << said;
}

TEST(ControllerSession, ItWaitsForTheReadersItIsToldOfBoundedAndSaysWhenTheyDidNotCome) {
  const config::Experiment e = experiment("blf", 1);
  {
    FakeRig rig(e);  // the recorder matches after 3 s: the first iteration starts then
    rig.telemetry_reader_count = 2;
    rig.readers_at = 3.0;
    ControllerSession s(e, rig, run_dir("wait_readers"), 0);
    s.wait_for_readers(2);
    rig.attach(s);
    ASSERT_EQ(s.run(), 0);
    ASSERT_FALSE(rig.trial.empty());
    EXPECT_GE(rig.clock, 3.0);
    for (const auto& ev : rig.events) EXPECT_EQ(ev.find("telemetry readers"), std::string::npos) << ev;
  }
  FakeRig rig(e);  // it never comes: the run starts after kListenerWait anyway, and says so
  expect_starts_without(e, rig, "wait_readers_none", 2, {}, "starting with 1 of 2 telemetry readers");
}

TEST(ControllerSession, ItWaitsForTheMonitorsReaderNotJustAnyReader) {
  const config::Experiment e = experiment("blf", 1);
  {
    FakeRig rig(e);  // a dashboard's reader is there from the start, the monitor's matches after 2.5 s
    rig.monitor_at = 2.5;
    ControllerSession s(e, rig, run_dir("wait_monitor"), 0);
    s.wait_for_readers(1, {"pam-monitor"});
    rig.attach(s);
    ASSERT_EQ(s.run(), 0);
    ASSERT_FALSE(rig.trial.empty());
    EXPECT_GE(rig.clock, 2.5);
    EXPECT_LT(rig.clock, ControllerSession::kListenerWait);
    for (const auto& ev : rig.events) EXPECT_EQ(ev.find("starting without"), std::string::npos) << ev;
  }
  {
    FakeRig rig(e);  // without --wait-for, the dashboard's reader is enough (as before)
    rig.monitor_at = 1e9;
    ControllerSession s(e, rig, run_dir("wait_monitor_not_asked"), 0);
    rig.attach(s);
    ASSERT_EQ(s.run(), 0);
    EXPECT_LT(rig.clock, 2.0);
  }
  FakeRig rig(e);  // no monitor at all: the run starts after kListenerWait anyway, and says whose reader it missed
  rig.monitor_at = 1e9;
  expect_starts_without(e, rig, "wait_monitor_none", 1, {"pam-monitor"},
                        "starting without a telemetry reader of pam-monitor after 10 s (matched: pam-foxglove)");
}

TEST(ControllerSession, ARestartContinuesFromTheLatestCommittedProfile) {
  const config::Experiment e = experiment();
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.stored[1] = expected.profiles[0];
  rig.stored[2] = expected.profiles[1];
  rig.corrupt_downloads = 1;  // the first download arrives damaged: fetched again
  ControllerSession s(e, rig, run_dir("restart"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.downloads, 2);
  ASSERT_EQ(rig.faults.size(), 1u);
  EXPECT_NE(rig.faults[0].find("download of the latest profile failed"), std::string::npos);
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{3}));
  EXPECT_EQ(rig.stored.at(3), expected.profiles[2]);  // from the loaded profile, as pam-sim
}

TEST(ControllerSession, AnIterationThePlantAbortsIsRerunFromTheSameProfile) {
  const config::Experiment e = experiment("blf", 2);
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.safe_once_at_sample = 150;  // the watchdog, in iteration 1
  ControllerSession s(e, rig, run_dir("rerun"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{1, 1, 2}));
  ASSERT_EQ(rig.faults.size(), 1u);
  EXPECT_NE(rig.faults[0].find("went safe (reason 1); rerunning it"), std::string::npos);
  // How far the interrupted start got, and how soon it answered its first state (issue 27's trips).
  EXPECT_NE(rig.faults[0].find(" states answered, first answer "), std::string::npos) << rig.faults[0];
  EXPECT_NE(rig.faults[0].find(" us after its state)"), std::string::npos) << rig.faults[0];
  EXPECT_EQ(rig.stored.at(1), expected.profiles[0]);
  EXPECT_EQ(rig.stored.at(2), expected.profiles[1]);
}

TEST(ControllerSession, InRealTimeAStateAheadIsAnsweredAtItsOwnIndexAndTheSkippedRowsKeepThePrevious) {
  // Issue 27, item 4: the plant slept through samples 101..103 of iteration 2 and its next state is
  // sample 104. The law answers 104 at sample 104's time; rows 101..103 keep iteration 1's profile.
  const config::Experiment e = config::load_experiment(
      "", {"trial.duration=0.03", "trial.period=0.0001", "law.name=blf", "trial.iterations=2", "plant.clock=realtime"});
  FakeRig rig(e);
  ControllerSession s(e, rig, run_dir("realtime_skip"), 0);
  rig.attach(s);
  rig.skip_after_sample = 0;
  // Iteration 1 whole, then the skip in iteration 2 (armed when iteration 2 starts).
  rig.on_start = [&](std::uint32_t k) {
    if (k == 2) rig.skip_after_sample = 100, rig.skip_periods = 3;
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(rig.stored.count(1), 1u);
  ASSERT_EQ(rig.stored.count(2), 1u);
  const std::size_t w = rig.stored.at(1).size() / e.trial.samples();
  const auto& p1 = rig.stored.at(1);
  const auto& p2 = rig.stored.at(2);
  for (std::size_t n = 101; n <= 103; ++n)
    for (std::size_t j = 0; j < w; ++j) EXPECT_EQ(p2[n * w + j], p1[n * w + j]) << "sample " << n << ", value " << j;
  // The law heard sample 104's time: its telemetry row says t = 104 periods.
  bool row_104 = false;
  for (const auto& b : rig.telemetry)
    for (std::uint32_t i = 0; i < b.count(); ++i)
      if (b.iteration() == 2 && b.rows()[i].sample() == 104) {
        row_104 = true;
        EXPECT_DOUBLE_EQ(b.rows()[i].t(), 104 * e.trial.period);
      }
  EXPECT_TRUE(row_104);
  // The answer to state 104 carries sample 104; no answer for 101..103 went out in iteration 2.
  std::size_t answers_2 = 0;
  for (const auto& c : rig.commands)
    if (c.iteration() == 2) {
      ++answers_2;
      EXPECT_TRUE(c.sample() < 101 || c.sample() > 103) << c.sample();
    }
  EXPECT_EQ(answers_2, e.trial.samples() - 3);
}

TEST(ControllerSession, InLockstepAStateAheadIsNotAnswered) {
  // Lockstep never skips: a state ahead of the next sample is not the one the plant waits for. The
  // start goes quiet, is restarted after 5 s, and the rerun (no skip) completes.
  const config::Experiment e = experiment("blf", 1);
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  ControllerSession s(e, rig, run_dir("lockstep_ahead"), 0);
  rig.attach(s);
  rig.skip_after_sample = 100;
  rig.skip_periods = 3;
  EXPECT_EQ(s.run(), 0);
  ASSERT_FALSE(rig.trial.empty());
  const std::uint64_t first = rig.trial.front().request_id();
  std::uint64_t last_of_first = 0;
  for (const auto& c : rig.commands)
    if (c.session() == first) last_of_first = std::max<std::uint64_t>(last_of_first, c.sample());
  EXPECT_EQ(last_of_first, 100u);
  ASSERT_FALSE(rig.faults.empty());
  EXPECT_NE(rig.faults[0].find("no state from pam-plant for 5 s"), std::string::npos) << rig.faults[0];
  EXPECT_EQ(rig.stored.at(1), expected.profiles[0]);  // the rerun, whole: pam-sim's profile
}

TEST(ControllerSession, ALatchedFaultWaitsForTheOperatorsClearNotForAnyStatusThatIsNotSafe) {
  // Issue 24: the plant process lost (or a rig fault) is latched; a plant that came back, or any
  // status that is not SAFE but still names the latched reason, is not a clear. Only SAFE_NONE is.
  for (const std::uint32_t reason : {msg::SAFE_PROCESS_LOST, msg::SAFE_RIG_FAULT}) {
    const config::Experiment e = experiment("blf", 2);
    const SimRun expected = sim_run(e);
    FakeRig rig(e);
    rig.safe_once_at_sample = 150;
    rig.safe_reason = reason;
    rig.after_safe = {{msg::PLANT_SAFE, reason},
                      {msg::PLANT_IDLE, reason},
                      {msg::PLANT_HOMING, reason},
                      {msg::PLANT_SAFE, reason},
                      {msg::PLANT_IDLE, msg::SAFE_NONE}};
    ControllerSession s(e, rig, run_dir("latched_" + std::to_string(reason)), 0);
    rig.attach(s);
    EXPECT_EQ(s.run(), 0);
    EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{1, 1, 2}));
    EXPECT_EQ(rig.after_safe_left_at_rerun, 0u) << "the rerun started before the operator's clear";
    ASSERT_FALSE(rig.faults.empty());
    EXPECT_NE(rig.faults[0].find("the rig reports a latched fault"), std::string::npos) << rig.faults[0];
    EXPECT_EQ(rig.stored.at(2), expected.profiles[1]);
  }
}

TEST(ControllerSession, APlantThatCameBackLatchedIsSeenAtOnceNotAfterFiveSecondsOfSilence) {
  // kill -9 of pam-plant in an iteration: the supervisor starts a new one, which latches "plant process
  // lost" from its record and says so with request id 0 (it knows nothing of the start). The controller
  // waits for the operator from that status on (it waited 5 s of silence before: seen in plant_killed).
  const config::Experiment e = experiment("blf", 2);
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.plant_restarts_latched_at_sample = 150;
  rig.after_safe = {{msg::PLANT_SAFE, msg::SAFE_PROCESS_LOST}, {msg::PLANT_IDLE, msg::SAFE_NONE}};
  ControllerSession s(e, rig, run_dir("came_back_latched"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  ASSERT_FALSE(rig.faults.empty());
  EXPECT_NE(rig.faults[0].find("the rig reports a latched fault (plant process lost"), std::string::npos)
      << rig.faults[0];
  for (const std::string& f : rig.faults) EXPECT_EQ(f.find("no state from pam-plant"), std::string::npos) << f;
  EXPECT_LT(rig.fault_times[0], 1.0) << "the latched status was not heard at once";
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{1, 1, 2}));
  EXPECT_EQ(rig.after_safe_left_at_rerun, 0u) << "the rerun started before the operator's clear";
  EXPECT_EQ(rig.stored.at(1), expected.profiles[0]);
  EXPECT_EQ(rig.stored.at(2), expected.profiles[1]);
}

TEST(ControllerSession, AStateFaultEndsTheRunAsDivergedWithNothingCommitted) {
  const config::Experiment e = experiment("blf", 2);
  FakeRig rig(e);
  rig.safe_once_at_sample = 10;
  rig.safe_reason = msg::SAFE_STATE_FAULT;
  ControllerSession s(e, rig, run_dir("diverged"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 3);
  EXPECT_TRUE(rig.stored.empty());
  EXPECT_FALSE(rig.finished());
}

TEST(ControllerSession, ANonFiniteStateAndStatesOfAnotherIterationAreNotAnswered) {
  const config::Experiment e = experiment("blf", 1);
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.nan_state_once = true;
  rig.stray_states = true;
  ControllerSession s(e, rig, run_dir("bad_states"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(s.dropped_states(), 1u);
  ASSERT_EQ(rig.faults.size(), 1u);
  EXPECT_NE(rig.faults[0].find("not finite or out of range"), std::string::npos);
  EXPECT_EQ(rig.commands.size(), e.trial.samples());  // one per good state, none for the others
  EXPECT_EQ(rig.stored.at(1), expected.profiles[0]);
}

TEST(ControllerSession, AStateFlaggedAsASensorFaultIsNotAnswered) {
  const config::Experiment e = experiment("blf", 1);
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.flagged_state_once = true;
  ControllerSession s(e, rig, run_dir("flagged"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(s.dropped_states(), 1u);
  ASSERT_EQ(rig.faults.size(), 1u);
  EXPECT_NE(rig.faults[0].find("flagged as a sensor fault"), std::string::npos);
  EXPECT_EQ(rig.commands.size(), e.trial.samples());
  EXPECT_EQ(rig.stored.at(1), expected.profiles[0]);
}

TEST(ControllerSession, ARefusedCommitIsSentAgain) {
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.refuse_commits = 2;
  ControllerSession s(e, rig, run_dir("refused"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.commits_refused, 2);
  EXPECT_EQ(rig.stored.size(), 1u);
  EXPECT_EQ(rig.summaries.size(), 1u);  // published once, after the commit that took
}

// controller_summary.csv holds iteration k's row before k's commit reaches memory, so a controller
// killed between memory's commit and its own write (Distributed.chaos, once in a fresh clone:
// iteration 1's row was missing for good, the restart going on from iteration 2) cannot lose it.
TEST(ControllerSession, AnIterationsSummaryRowIsOnDiskBeforeItsCommit) {
  const config::Experiment e = experiment();
  FakeRig rig(e);
  const std::string dir = run_dir("row_before_commit");
  std::vector<std::uint32_t> last_row_at_commit;
  rig.on_commit = [&](std::uint32_t) {
    last_row_at_commit.push_back(io::read_summary_csv(dir + "/controller_summary.csv").back().iteration);
  };
  ControllerSession s(e, rig, dir, 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(last_row_at_commit, (std::vector<std::uint32_t>{1, 2, 3}));
}

// A row written before a commit that did not happen: a refused commit drops it again, and a restart
// keeps only the rows up to the latest committed iteration.
TEST(ControllerSession, ARowWhoseCommitDidNotHappenIsDroppedAtTheNextStart) {
  const config::Experiment e = experiment();  // 3 iterations
  const SimRun expected = sim_run(e);
  const std::string dir = run_dir("row_not_committed");
  {
    FakeRig rig(e);
    rig.disk_full = true;  // every commit refused for good: the run ends after iteration 1
    ControllerSession s(e, rig, dir, 0);
    rig.attach(s);
    EXPECT_EQ(s.run(), ControllerSession::kStoreFull);
    EXPECT_TRUE(io::read_summary_csv(dir + "/controller_summary.csv").empty());
  }
  // As if killed after writing row 3 with memory holding 1 and 2 only.
  std::vector<math::IterationMetrics> rows(3);
  for (std::uint32_t k = 1; k <= 3; ++k) rows[k - 1].iteration = k, rows[k - 1].J = 99.0;
  io::write_summary_csv(dir + "/controller_summary.csv", rows);
  config::Experiment two = e;
  two.trial.iterations = 2;  // nothing left to run: only the start's own work
  FakeRig rig(two);
  rig.stored[1] = expected.profiles[0];
  rig.stored[2] = expected.profiles[1];
  ControllerSession s(two, rig, dir, 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  const auto kept = io::read_summary_csv(dir + "/controller_summary.csv");
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept.back().iteration, 2u);
}

TEST(ControllerSession, ARefusedLineageExitsWithTwo) {
  const config::Experiment e = experiment("blf", 1);
  FakeRig rig(e);
  rig.refuse_open = true;
  ControllerSession s(e, rig, run_dir("refused_lineage"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 2);
  EXPECT_TRUE(rig.trial.empty());
}

TEST(ControllerSession, APlantThatDoesNotAnswerIsAskedAgainAndReported) {
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.plant_silent_iterations = 1;  // the first start request is lost
  ControllerSession s(e, rig, run_dir("silent"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  std::size_t starts = 0;
  for (const auto& t : rig.trial) starts += t.action() == msg::TRIAL_START;
  EXPECT_GE(starts, 2u);  // sent again until the plant answers
  EXPECT_EQ(rig.stored.size(), 1u);
  // The copy goes out soon: 0.05 s after the first, not 0.5 s (util/resend.hpp; the loop looks every 0.05-0.1 s).
  ASSERT_GE(rig.start_times.size(), 2u);
  EXPECT_NEAR(rig.start_times[1] - rig.start_times[0], 0.05, 0.011);
}

TEST(ControllerSession, AStartRequestIsSentAgainEveryTenthOfASecondUntilThePlantAnswers) {
  // Copies lost while pam-plant's reader is not matched yet (discovery, the security handshake: up to
  // 2.3 s seen at start-up): the copy after the match goes out within 0.1 s of it (it waited up to
  // 0.5 s, every pamctl run that met a slow match paid it; 2026-12-24).
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.plant_silent_iterations = 8;  // the first 8 copies are lost
  ControllerSession s(e, rig, run_dir("start_cap"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  ASSERT_GE(rig.start_times.size(), 9u);
  for (std::size_t i = 1; i < 9; ++i) EXPECT_LE(rig.start_times[i] - rig.start_times[i - 1], 0.1 + 0.011) << i;
  EXPECT_LE(rig.start_times[8] - rig.start_times[0], 0.8);
  EXPECT_EQ(rig.stored.size(), 1u);
}

TEST(ControllerSession, AMemoryRequestLostBeforeDiscoveryIsSentAgainWithinAFewHundredMilliseconds) {
  // The first three copies of the first request go out before pam-memory's reader is matched (start-up):
  // the fourth, 0.35 s after the first, is answered (a fixed interval of 1 s took 3 s).
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.memory_lost = 3;
  ControllerSession s(e, rig, run_dir("memory_lost"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  ASSERT_GE(rig.memory_request_times.size(), 4u);
  const auto& t = rig.memory_request_times;
  EXPECT_NEAR(t[1] - t[0], 0.05, 0.011);
  EXPECT_NEAR(t[2] - t[0], 0.15, 0.011);
  EXPECT_NEAR(t[3] - t[0], 0.35, 0.011);
  EXPECT_EQ(rig.stored.size(), 1u);
}

TEST(ControllerSession, WhenMemoryServesTheLastGoodIterationTheRunGoesOnFromIt) {
  // The latest of three was damaged: memory quarantined it and served iteration 2.
  const config::Experiment e = experiment();
  const SimRun expected = sim_run(e);
  FakeRig rig(e);
  rig.stored[1] = expected.profiles[0];
  rig.stored[2] = expected.profiles[1];
  rig.stored[3] = std::vector<double>(expected.profiles[2].size(), 7.0);
  rig.latest_damaged = true;
  ControllerSession s(e, rig, run_dir("quarantined"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 0);
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{3}));
  EXPECT_EQ(rig.stored.at(3), expected.profiles[2]);  // iteration 3 again, from iteration 2's profile
  ASSERT_FALSE(rig.faults.empty());
  EXPECT_NE(rig.faults[0].find("memory served iteration 2, expected 3"), std::string::npos) << rig.faults[0];
}

TEST(ControllerSession, AFullDiskIsAFinalErrorWithItsOwnExitCode) {
  const config::Experiment e = experiment("pd-ilc", 2);
  FakeRig rig(e);
  rig.disk_full = true;
  ControllerSession s(e, rig, run_dir("disk_full"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), ControllerSession::kStoreFull);
  EXPECT_EQ(rig.started(), (std::vector<std::uint32_t>{1}));  // not run again and again
  EXPECT_NE(rig.faults.back().find("refused for good: store: the disk holding memory.sqlite is full"),
            std::string::npos)
      << rig.faults.back();
}

TEST(ControllerSession, AMemoryThatNeverAnswersIsAFinalErrorAfterItsDeadline) {
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.memory_silent = true;
  ControllerSession s(e, rig, run_dir("memory_silent"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 1);
  EXPECT_NEAR(rig.clock, MemoryClient::kReplyDeadline, 1.0);
  // 0, 0.05, 0.15, 0.35, 0.75 s, then every second to the 60 s deadline: 64 or 65 copies.
  EXPECT_GE(rig.memory_requests, 63);
  EXPECT_LE(rig.memory_requests, 66);
  ASSERT_FALSE(rig.faults.empty());
  EXPECT_NE(rig.faults.back().find("pam-memory did not answer for 60 s (open the lineage); giving up"),
            std::string::npos)
      << rig.faults.back();
}

TEST(ControllerSession, APlantThatNeverStartsIsAFinalErrorAfterItsDeadline) {
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.plant_silent_iterations = 1000;
  ControllerSession s(e, rig, run_dir("plant_silent"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 1);
  EXPECT_LT(rig.clock, ControllerSession::kPlantStartDeadline + 2.0);
  EXPECT_NE(rig.faults.back().find("pam-plant did not start iteration 1 in 60 s; giving up"), std::string::npos)
      << rig.faults.back();
  EXPECT_TRUE(rig.stored.empty());
}

TEST(ControllerSession, AnUploadAStuckReaderHoldsUpIsRetriedThenAFinalErrorNamingTheReaders) {
  const config::Experiment e = experiment("pd-ilc", 1);
  FakeRig rig(e);
  rig.stuck_upload_readers = 1;
  ControllerSession s(e, rig, run_dir("stuck_reader"), 0);
  rig.attach(s);
  EXPECT_EQ(s.run(), 1);
  EXPECT_TRUE(rig.stored.empty());
  ASSERT_EQ(rig.faults.size(), static_cast<std::size_t>(MemoryClient::kUploadAttempts));
  EXPECT_NE(rig.faults.front().find("(2 readers on memory/upload; 1 expected); retrying"), std::string::npos)
      << rig.faults.front();
  EXPECT_NE(rig.faults.back().find("giving up after 10 attempts"), std::string::npos) << rig.faults.back();
}

}  // namespace
}  // namespace pam::services
