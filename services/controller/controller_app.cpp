// pam-controller: the control law and the orchestration of iterations.
// Reads pam/<rig>/plant/state, pam/<rig>/trial/status, pam/<rig>/memory/reply and
// pam/<rig>/memory/download; writes pam/<rig>/valve/command, pam/<rig>/trial/command,
// pam/<rig>/controller/telemetry (every sample), pam/<rig>/controller/metrics (every iteration),
// pam/<rig>/memory/request, pam/<rig>/memory/upload and pam/<rig>/health.
// Before iteration k it loads the latest committed profile of its lineage (rig, law, hash of the
// law's configuration) from pam-memory; after it, it uploads iteration k's profile and commits it.
// A restarted controller goes on from the last committed iteration; the interrupted one is rerun.
// Exits 0 when the experiment is done, 3 when the law diverged.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <chrono>
#include <cmath>
#include <mutex>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "config/experiment_config.hpp"
#include "dds/topics.hpp"
#include "io/run_files.hpp"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/profile_transfer.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/controller/controller_core.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

using Clock = std::chrono::steady_clock;

using util::seconds_since;

class ControllerApp {
 public:
  ControllerApp(const config::Experiment& e, const ServiceOptions& o)
      : e_(e),
        o_(o),
        core_(e),
        rho_col_(core_.column("rho")),
        varrho_col_(core_.column("varrho")),
        ctx_(o.dds, "pam-controller"),
        state_r_(ctx_.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(e.rig), "per_sample",
                                            bus::Transport::UdpLoopback)),
        status_r_(ctx_.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(e.rig), "latched")),
        reply_r_(ctx_.reader<msg::MemoryReplyPubSubType>(bus::topic::memory_reply(e.rig), "request")),
        download_r_(ctx_.reader<msg::ProfileChunkPubSubType>(bus::topic::memory_download(e.rig), "chunks",
                                                             bus::Transport::UdpLoopback)),
        command_w_(ctx_.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(e.rig), "per_sample")),
        trial_w_(ctx_.writer<msg::TrialCommandPubSubType>(bus::topic::trial_command(e.rig), "request")),
        telemetry_w_(ctx_.writer<msg::ControllerTelemetryPubSubType>(bus::topic::telemetry(e.rig), "telemetry")),
        metrics_w_(ctx_.writer<msg::IterationSummaryPubSubType>(bus::topic::metrics(e.rig), "latched")),
        request_w_(ctx_.writer<msg::MemoryRequestPubSubType>(bus::topic::memory_request(e.rig), "request")),
        upload_w_(ctx_.writer<msg::ProfileChunkPubSubType>(bus::topic::memory_upload(e.rig), "chunks")),
        health_(ctx_, e.rig, "controller"),
        // Request ids unique across restarts: the start time in microseconds, then counting.
        next_id_(static_cast<std::uint64_t>(
            std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count())) {}

  ~ControllerApp() { ctx_.listen(state_r_.get(), nullptr); }

  int run() {
    listener_.app = this;
    ctx_.listen(state_r_.get(), &listener_);
    const std::string hash = config::lineage_identity(e_);
    spdlog::info("rig '{}', law {}, config hash {}, {} iterations of {} samples", e_.rig, core_.law_name(), hash,
                 e_.trial.iterations, core_.samples());
    // Lineage, and what it already holds.
    msg::MemoryRequest open;
    open.kind(msg::MEM_OPEN);
    open.law(core_.law_name());
    open.config_hash(hash);
    open.former_config_hash(config::law_config_hash(e_));  // finds a lineage stored before the identity changed
    open.width(core_.width());
    open.samples(core_.samples());
    auto reply = request(open, "open the lineage");
    if (!reply) return 1;
    if (!reply->ok()) {
      spdlog::error("memory refused the lineage: {}", reply->error().to_string());
      return 2;
    }
    lineage_ = reply->lineage_id();
    std::uint32_t committed = reply->iteration();
    spdlog::info("lineage {}: latest committed iteration {}", lineage_, committed);
    read_summary();
    if (committed > 0 && !load_latest(committed)) return 1;
    wait_for_listeners();

    for (std::uint32_t k = committed + 1; k <= e_.trial.iterations && !g_stop; ++k) {
      const auto result = run_iteration(k);
      if (!result) return g_stop ? 0 : 1;
      if (*result == Outcome::Diverged) return 3;
      if (*result == Outcome::Rerun) {
        --k;
        continue;
      }
      if (!commit(k)) return g_stop ? 0 : 1;
      core_.advance();
    }
    if (g_stop) return 0;
    msg::TrialCommand finish;
    finish.request_id(++next_id_);
    finish.action(msg::TRIAL_FINISH);
    trial_w_.write(finish);
    health_.event(e_.trial.iterations, "experiment done: " + std::to_string(e_.trial.iterations) + " iterations");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last messages go out
    return 0;
  }

 private:
  enum class Outcome { Done, Rerun, Diverged };

  // Sends a memory request until its reply comes (every second), or until a stop.
  std::optional<msg::MemoryReply> request(msg::MemoryRequest req, const std::string& what) {
    req.request_id(++next_id_);
    req.lineage_id(lineage_);
    auto sent = Clock::now() - std::chrono::seconds(10);
    auto waiting_since = Clock::now();
    bool warned = false;
    msg::MemoryReply r;
    while (!g_stop) {
      if (seconds_since(sent) > 1.0) {
        request_w_.write(req);
        sent = Clock::now();
      }
      if (!warned && seconds_since(waiting_since) > 3.0) {
        health_.fault(0, "waiting for pam-memory to " + what);
        warned = true;
      }
      ctx_.wait(0.1);
      while (reply_r_.take(r))
        if (r.request_id() == req.request_id()) return r;
      health_.tick(0);
    }
    return std::nullopt;
  }

  bool load_latest(std::uint32_t committed) {
    for (int attempt = 1; !g_stop; ++attempt) {
      msg::MemoryRequest req;
      req.kind(msg::MEM_LOAD_LATEST);
      auto r = request(req, "load the latest profile");
      if (!r) return false;
      if (!r->ok()) {
        spdlog::error("memory cannot serve the latest profile: {}", r->error().to_string());
        return false;
      }
      ProfileAssembler in;
      in.expect(r->transfer_id(), core_.samples() * core_.width());
      const auto start = Clock::now();
      msg::ProfileChunk c;
      while (!in.complete() && !in.bad() && seconds_since(start) < 10.0 && !g_stop) {
        ctx_.wait(0.1);
        while (download_r_.take(c)) in.add(c);
      }
      if (in.complete() && util::profile_checksum(in.data().data(), in.data().size()) == r->checksum()) {
        core_.set_previous(std::move(in.data()));
        spdlog::info("loaded iteration {} ({} values) from memory", r->iteration(), core_.previous().size());
        if (r->iteration() != committed) spdlog::warn("memory served iteration {}, expected {}", r->iteration(), committed);
        return true;
      }
      health_.fault(0, "download of the latest profile failed (attempt " + std::to_string(attempt) + "), retrying");
    }
    return false;
  }

  // Give a monitor that starts with us the time to match, so it sees the first iteration whole
  // (bounded: the loop never waits for a monitor once it runs).
  void wait_for_listeners() {
    const auto start = Clock::now();
    while (telemetry_w_.matched() == 0 && seconds_since(start) < 5.0 && !g_stop) ctx_.wait(0.05);
  }

  // The per-sample path, run inside the state reader's listener (Fast DDS's receive thread): one
  // thread wake-up per hop instead of two. The main thread only starts iterations, reads the
  // plant's status and checks time-outs; loop_ and the core are shared under mutex_. The main
  // thread never takes from state_r_ (that would deadlock with a listener holding the reader).
  struct Loop {
    bool active = false;
    std::uint32_t k = 0;
    std::uint64_t session = 0;
    bool running = false;
    Clock::time_point last_state;
    msg::ValveCommand last;
    bool have_last = false;
  };

  void on_states() {
    std::lock_guard<std::mutex> lock(mutex_);
    msg::PlantState s;
    while (state_r_.take(s)) {
      if (!loop_.active || s.iteration() != loop_.k) continue;
      if (!std::isfinite(s.x1()) || !std::isfinite(s.x2()) || std::abs(s.x1()) > e_.plant.x1_limit ||
          std::abs(s.x2()) > e_.plant.x2_limit) {
        if (dropped_states_++ == 0) health_.fault(loop_.k, "dropped a plant state that is not finite or out of range");
        continue;
      }
      loop_.running = true;
      loop_.last_state = Clock::now();
      if (s.sample() == core_.next_sample() && s.sample() < core_.samples()) {
        const sim::ControlSample c = core_.step(s.sample(), {s.x1(), s.x2()});
        loop_.last.session(loop_.session);
        loop_.last.iteration(loop_.k);
        loop_.last.sample(s.sample());
        loop_.last.u(c.out.u);
        loop_.last.u_l(c.valves.u_l);
        loop_.last.u_r(c.valves.u_r);
        loop_.have_last = true;
        command_w_.write(loop_.last);
        publish_telemetry(loop_.k, s.sample(), c);
      } else if (loop_.have_last && s.sample() == loop_.last.sample()) {
        command_w_.write(loop_.last);  // the plant did not get it: the same answer again
      }
    }
  }

  // After a latched rig fault: nothing runs until the plant reports it cleared. False if stopped.
  bool wait_for_clear(std::uint32_t k) {
    msg::TrialStatus st;
    while (!g_stop) {
      ctx_.wait(0.2);
      while (status_r_.take(st))
        if (st.state() != msg::PLANT_SAFE) {
          health_.event(k, "the rig fault was cleared; rerunning iteration " + std::to_string(k));
          return true;
        }
      health_.tick(k);
    }
    return false;
  }

  // Runs iteration k on the plant. Nothing on success means stopped or a fatal error.
  std::optional<Outcome> run_iteration(std::uint32_t k) {
    msg::TrialCommand start;
    start.request_id(++next_id_);
    start.action(msg::TRIAL_START);
    start.iteration(k);
    start.seed(e_.trial.seed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      core_.begin(k);
      loop_ = Loop{};
      loop_.active = true;
      loop_.k = k;
      loop_.session = start.request_id();
      loop_.last_state = Clock::now();
    }
    struct Deactivate {
      ControllerApp& app;
      ~Deactivate() {
        std::lock_guard<std::mutex> lock(app.mutex_);
        app.loop_.active = false;
      }
    } deactivate{*this};
    const auto t0 = Clock::now();
    auto sent = Clock::now() - std::chrono::seconds(10);
    bool warned = false;
    msg::TrialStatus st;
    while (!g_stop) {
      bool running = false;
      double quiet = 0.0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        running = loop_.running;
        quiet = seconds_since(loop_.last_state);
      }
      if (!running && seconds_since(sent) > 0.5) {
        trial_w_.write(start);
        sent = Clock::now();
        if (!warned && seconds_since(t0) > 3.0) {
          health_.fault(k, "waiting for pam-plant to start iteration " + std::to_string(k) + " (homing, or not there)");
          warned = true;
        }
      }
      ctx_.wait(running ? 0.05 : 0.1);
      while (status_r_.take(st)) {
        if (st.request_id() != start.request_id()) continue;
        if (st.state() == msg::PLANT_RUNNING) {
          std::lock_guard<std::mutex> lock(mutex_);
          // The silence check counts from the start of running, not from the start request:
          // homing from an end stop takes 5.4 s, which read as "no state for 5 s" (seen in a test).
          if (!loop_.running) loop_.last_state = Clock::now();
          loop_.running = true;
        }
        if (st.state() == msg::PLANT_DONE && st.iteration() == k) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (core_.next_sample() == core_.samples()) {
            loop_.active = false;
            return finish_iteration(k, t0);
          }
        }
        if (st.state() == msg::PLANT_SAFE && st.safe_reason() == msg::SAFE_RIG_FAULT) {
          health_.fault(k, "iteration " + std::to_string(k) +
                               ": the rig reports a latched fault (pam-plant's log says which); waiting for an operator "
                               "to inspect the rig and run pamctl clear-fault");
          return wait_for_clear(k) ? Outcome::Rerun : std::optional<Outcome>{};
        }
        if (st.state() == msg::PLANT_SAFE) {
          if (st.safe_reason() == msg::SAFE_STATE_FAULT) {
            health_.fault(k, "iteration " + std::to_string(k) + ": the plant state left its limits (diverged)");
            return Outcome::Diverged;
          }
          health_.fault(k, "iteration " + std::to_string(k) + ": the plant went safe (reason " +
                               std::to_string(st.safe_reason()) + "); rerunning it");
          return Outcome::Rerun;
        }
      }
      if (running && quiet > 5.0) {
        health_.fault(k, "no state from pam-plant for 5 s in iteration " + std::to_string(k) + "; restarting it");
        return Outcome::Rerun;
      }
      health_.tick(k);
    }
    return std::nullopt;
  }

  // Adds sample n to the telemetry batch; sends the batch when full or at the iteration's end.
  void publish_telemetry(std::uint32_t k, std::uint64_t n, const sim::ControlSample& c) {
    if (batch_.count() > 0 && batch_.iteration() != k) batch_.count(0);
    batch_.iteration(k);
    msg::TelemetryRow& t = batch_.rows()[batch_.count()];
    t.sample(n);
    t.t(c.row.t);
    t.x1(c.row.x1);
    t.x2(c.row.x2);
    t.x1d(c.row.x1d);
    t.x2d(c.row.x2d);
    t.e1(c.row.e1);
    t.e2(c.row.e2);
    t.s(c.row.s);
    t.s_phi(c.row.s_phi);
    t.u1(c.row.u1);
    t.u2(c.row.u2);
    t.u(c.row.u);
    t.u_l(c.row.u_l);
    t.u_r(c.row.u_r);
    const std::size_t w = core_.width();
    t.rho(rho_col_ >= 0 ? core_.current()[n * w + static_cast<std::size_t>(rho_col_)] : 0.0);
    t.varrho(varrho_col_ >= 0 ? core_.current()[n * w + static_cast<std::size_t>(varrho_col_)] : 0.0);
    t.fault(c.out.fault);
    t.clipped(c.valves.clipped);
    batch_.count(batch_.count() + 1);
    if (batch_.count() == msg::TELEMETRY_ROWS || n + 1 == core_.samples()) {
      telemetry_w_.write(batch_);
      batch_.count(0);
    }
  }

  Outcome finish_iteration(std::uint32_t k, Clock::time_point t0) {
    metrics_ = core_.finish();
    spdlog::info("iteration {} done in {:.2f} s: J = {:.4g}, max|e1| (t >= 2 s) = {:.4g}", k, seconds_since(t0),
                 metrics_.J, metrics_.max_abs_e1_after_settle);
    return Outcome::Done;
  }

  bool commit(std::uint32_t k) {
    const auto& profile = core_.current();
    const std::uint64_t checksum = util::profile_checksum(profile.data(), profile.size());
    for (int attempt = 1; !g_stop; ++attempt) {
      const std::uint64_t transfer = ++next_id_;
      // The commit request must not overtake the chunks: wait until memory has them all.
      if (!send_profile(upload_w_, lineage_, k, transfer, profile) || !upload_w_.wait_acknowledged(20.0)) {
        health_.fault(k, "upload of iteration " + std::to_string(k) + " did not go out whole; retrying");
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        continue;
      }
      msg::MemoryRequest req;
      req.kind(msg::MEM_COMMIT);
      req.iteration(k);
      req.transfer_id(transfer);
      req.checksum(checksum);
      auto r = request(req, "commit iteration " + std::to_string(k));
      if (!r) return false;
      if (r->ok()) {
        publish_summary(k);
        return true;
      }
      health_.fault(k, "commit of iteration " + std::to_string(k) + " refused: " + r->error().to_string() + "; retrying");
      if (attempt >= 20) {
        spdlog::error("giving up on committing iteration {}", k);
        return false;
      }
    }
    return false;
  }

  void publish_summary(std::uint32_t k) {
    msg::IterationSummary m;
    m.iteration(k);
    m.J(metrics_.J);
    m.constraint_ok(metrics_.constraint_ok);
    m.theorem_bound_ok(metrics_.theorem_bound_ok);
    m.max_abs_e1(metrics_.max_abs_e1);
    m.max_abs_e1_after_2s(metrics_.max_abs_e1_after_settle);
    m.rms_e1(metrics_.rms_e1);
    m.max_abs_u(metrics_.max_abs_u);
    m.rms_u(metrics_.rms_u);
    m.valve_clipped_samples(metrics_.valve_clipped_samples);
    m.samples(metrics_.samples);
    metrics_w_.write(m);
    metrics_.iteration = k;
    // The controller's own summary: rows of committed iterations only, rewritten whole.
    while (!rows_.empty() && rows_.back().iteration >= k) rows_.pop_back();
    rows_.push_back(metrics_);
    io::write_summary_csv(summary_path(), rows_);
    health_.event(k, "committed iteration " + std::to_string(k));
  }

  std::string summary_path() const { return o_.run_dir + "/controller_summary.csv"; }

  // After a restart, the rows written before it.
  void read_summary() {
    if (!std::filesystem::exists(summary_path())) return;
    try {
      rows_ = io::read_summary_csv(summary_path());
    } catch (const std::exception& ex) {
      spdlog::warn("ignoring {}: {}", summary_path(), ex.what());
      rows_.clear();
    }
  }

  config::Experiment e_;
  ServiceOptions o_;
  ControllerCore core_;
  // Telemetry's rho and varrho: their columns in the law's profile layout (-1: the law has none).
  int rho_col_, varrho_col_;
  bus::DdsContext ctx_;
  bus::Reader<msg::PlantState> state_r_;
  bus::Reader<msg::TrialStatus> status_r_;
  bus::Reader<msg::MemoryReply> reply_r_;
  bus::Reader<msg::ProfileChunk> download_r_;
  bus::Writer<msg::ValveCommand> command_w_;
  bus::Writer<msg::TrialCommand> trial_w_;
  bus::Writer<msg::ControllerTelemetry> telemetry_w_;
  bus::Writer<msg::IterationSummary> metrics_w_;
  bus::Writer<msg::MemoryRequest> request_w_;
  bus::Writer<msg::ProfileChunk> upload_w_;
  HealthPublisher health_;
  std::uint64_t next_id_;
  std::uint64_t lineage_ = 0;
  math::IterationMetrics metrics_;
  std::vector<math::IterationMetrics> rows_;
  msg::ControllerTelemetry batch_;
  std::uint64_t dropped_states_ = 0;
  std::mutex mutex_;
  Loop loop_;
  struct StateListener final : bus::fdds::DataReaderListener {
    ControllerApp* app = nullptr;
    void on_data_available(bus::fdds::DataReader*) override { app->on_states(); }
  } listener_;
};

int run_controller(const config::Experiment& e, const ServiceOptions& o) {
  if (e.plant_service.clock == "realtime") apply_realtime_priority(e.plant_service.realtime_priority);
  ControllerApp app(e, o);
  return app.run();
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(argc, argv, "pam-controller", "the learning control law and the iterations",
                                     nullptr, pam::services::run_controller);
}
