#include "services/controller/controller_session.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "config/experiment_config.hpp"
#include "io/run_files.hpp"
#include "services/common/wire_enums.hpp"
#include "util/resend.hpp"

namespace pam::services {

ControllerSession::ControllerSession(const config::Experiment& e, ControllerPort& port, std::string run_dir,
                                     std::uint64_t first_id)
    : e_(e),
      realtime_(e.plant_service.realtime()),
      port_(port),
      health_(port.health()),
      run_dir_(std::move(run_dir)),
      ids_(first_id),
      memory_(port, ids_),
      core_(e),
      rho_col_(core_.column("rho")),
      varrho_col_(core_.column("varrho")) {}

int ControllerSession::run() {
  const std::string hash = config::lineage_identity(e_);
  spdlog::info("rig '{}', law {}, config hash {}, {} iterations of {} samples", e_.rig, core_.law_name(), hash,
               e_.trial.iterations, core_.samples());
  // Lineage, and what it already holds.
  std::optional<Lineage> lineage;
  try {
    lineage = memory_.open(core_.law_name(), hash, config::law_config_hash(e_), core_.width(), core_.samples());
  } catch (const std::runtime_error& err) {
    spdlog::error("{}", err.what());
    return memory_.fatal() ? kStoreFull : 2;
  }
  if (!lineage) return 1;
  std::uint32_t committed = lineage->committed;
  spdlog::info("lineage {}: latest committed iteration {}", lineage->id, committed);
  if (committed > 0) {
    auto profile = memory_.load_latest(core_.samples() * core_.width(), committed);
    if (!profile) return 1;
    committed = profile->iteration;  // the latest good one
    core_.set_previous(std::move(profile->data));
  }
  read_summary(committed);
  wait_for_listeners();

  for (std::uint32_t k = committed + 1; k <= e_.trial.iterations && !port_.stop_requested(); ++k) {
    const auto result = run_iteration(k);
    if (!result) return port_.stop_requested() ? 0 : 1;
    if (*result == Outcome::Diverged) return 3;
    if (*result == Outcome::Rerun) {
      --k;
      continue;
    }
    // The row goes to controller_summary.csv before the commit: a controller killed after memory
    // committed but before its own row was written (seen in Distributed.chaos) never wrote it, as its
    // restart goes on after the committed iteration. A row whose commit did not happen is dropped
    // here, or at the next start (read_summary), or replaced when the iteration runs again.
    write_summary_row(k);
    if (!memory_.commit(k, core_.current())) {
      drop_summary_row(k);
      return port_.stop_requested() ? 0 : memory_.fatal() ? kStoreFull : 1;
    }
    publish_summary(k);
    core_.advance();
  }
  if (port_.stop_requested()) return 0;
  TrialRequest finish;
  finish.request_id = ids_.next();
  finish.action = to_wire(TrialAction::Finish);
  port_.send(finish);
  health_.event(e_.trial.iterations, "experiment done: " + std::to_string(e_.trial.iterations) + " iterations");
  port_.sleep(0.2);  // let the last messages go out
  return 0;
}

// Give a monitor (and a recorder: pamctl up --record) that starts with us the time to match, so
// it sees the first iteration whole (bounded: the loop never waits for a reader once it runs).
void ControllerSession::wait_for_listeners() {
  const double start = port_.now();
  const auto missing = [this] {
    std::string m;
    for (const auto& p : wait_for_)
      if (!port_.telemetry_reader_of(p)) m += (m.empty() ? "" : ", ") + p;
    return m;
  };
  while ((port_.telemetry_readers() < wait_readers_ || !missing().empty()) && port_.now() - start < kListenerWait &&
         !port_.stop_requested())
    port_.wait(0.05);
  if (port_.stop_requested()) return;
  const std::string after = " after " + std::to_string(static_cast<int>(kListenerWait)) + " s";
  if (port_.telemetry_readers() < wait_readers_)
    health_.event(0, "starting with " + std::to_string(port_.telemetry_readers()) + " of " +
                         std::to_string(wait_readers_) + " telemetry readers" + after);
  if (const std::string m = missing(); !m.empty())
    health_.event(0, "starting without a telemetry reader of " + m + after +
                         " (matched: " + port_.telemetry_reader_names() + ")");
}

void ControllerSession::on_state(const PlantSample& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!loop_.active || s.iteration != loop_.k) return;
  // A measurement the plant flags as not valid (StateFlag::SensorFault) is dropped like one that is not finite.
  if ((s.flags & to_wire(StateFlag::SensorFault)) != 0) {
    if (dropped_states_++ == 0) health_.fault(loop_.k, "dropped a plant state flagged as a sensor fault");
    return;
  }
  if (!std::isfinite(s.x1) || !std::isfinite(s.x2) || std::abs(s.x1) > e_.plant.x1_limit ||
      std::abs(s.x2) > e_.plant.x2_limit) {
    if (dropped_states_++ == 0) health_.fault(loop_.k, "dropped a plant state that is not finite or out of range");
    return;
  }
  loop_.running = true;
  loop_.last_state = port_.now();
  // Realtime: the sample index is the plant's time. A state ahead of the next sample means the plant
  // skipped periods (it slept through them) or their states were overwritten unread: the law answers
  // this one at its own index, and the samples between keep what was learned before. Only once this
  // start has answered a state: a state of the start before (same iteration) may still be on its way.
  if (realtime_ && loop_.answered > 0 && s.sample > core_.next_sample() && s.sample < core_.samples())
    core_.skip_to(s.sample);
  if (s.sample == core_.next_sample() && s.sample < core_.samples()) {
    const double arrived = loop_.last_state;
    const sim::ControlSample c = core_.step(s.sample, {s.x1, s.x2});
    loop_.last = {loop_.session, loop_.k, s.sample, c.out.u, c.valves.u_l, c.valves.u_r};
    loop_.have_last = true;
    port_.send(loop_.last);
    ++loop_.answered;
    if (s.sample == 0) loop_.first_delay = port_.now() - arrived;
    publish_telemetry(loop_.k, s.sample, c);
  } else if (loop_.have_last && s.sample == loop_.last.sample) {
    port_.send(loop_.last);  // the plant did not get it: the same answer again
  }
}

// After a latched fault (a rig fault, the plant process lost): nothing runs until the plant
// reports it cleared by an operator, i.e. a status that is not SAFE and says SAFE_NONE; a status
// that is merely not SAFE (a plant that came back, a late one) is not a clear. False if stopped.
bool ControllerSession::wait_for_clear(std::uint32_t k) {
  PlantView st;
  while (!port_.stop_requested()) {
    port_.wait(0.2);
    while (port_.take(st))
      if (st.state != to_wire(PlantMode::Safe) && st.safe_reason == to_wire(SafeReason::None)) {
        health_.event(k, "the rig fault was cleared; rerunning iteration " + std::to_string(k));
        return true;
      }
    health_.tick(k);
  }
  return false;
}

// Runs iteration k on the plant. Nothing on success means stopped or a fatal error.
std::optional<ControllerSession::Outcome> ControllerSession::run_iteration(std::uint32_t k) {
  TrialRequest start;
  start.request_id = ids_.next();
  start.action = to_wire(TrialAction::Start);
  start.iteration = k;
  start.seed = e_.trial.seed;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    core_.begin(k);
    loop_ = Loop{};
    loop_.active = true;
    loop_.k = k;
    loop_.session = start.request_id;
    loop_.last_state = port_.now();
  }
  struct Deactivate {
    ControllerSession& s;
    ~Deactivate() {
      std::lock_guard<std::mutex> lock(s.mutex_);
      s.loop_.active = false;
    }
  } deactivate{*this};
  const double t0 = port_.now();
  // The start request: 0, 0.05, 0.15 s, then every 0.1 s until the plant runs it (while it homes too: a
  // plant dedupes copies by request id): a copy lost before the match is followed within 0.1 s of it.
  util::Resend resend(0.05, 0.1);
  double last_heard = t0;  // the plant's last status for this start (homing counts as progress)
  bool warned = false;
  double done_seen = -1.0;  // realtime: when the plant said DONE before every sample was answered
  PlantView st;
  while (!port_.stop_requested()) {
    bool running = false;
    double quiet = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running = loop_.running;
      quiet = port_.now() - loop_.last_state;
      if (done_seen >= 0.0 && (core_.next_sample() == core_.samples() || port_.now() - done_seen > 0.1)) {
        core_.skip_to(core_.samples());
        return finish_iteration(k, t0);
      }
    }
    if (!running && resend.due(port_.now())) {
      port_.send(start);
      if (!warned && port_.now() - t0 > 3.0) {
        health_.fault(k, "waiting for pam-plant to start iteration " + std::to_string(k) + " (homing, or not there)");
        warned = true;
      }
      if (port_.now() - last_heard > kPlantStartDeadline) {
        health_.fault(k, "pam-plant did not start iteration " + std::to_string(k) + " in " +
                             std::to_string(static_cast<int>(kPlantStartDeadline)) + " s; giving up");
        return std::nullopt;
      }
    }
    port_.wait(running ? 0.05 : resend.wait_for(port_.now(), 0.1));
    bool ours_running = running;  // this start's RUNNING heard, before this pass or in it
    while (port_.take(st)) {
      // A status of another start is an earlier one's, except a latched fault once this start runs: a
      // pam-plant that came back (a new process knows nothing of this start, its statuses carry request
      // id 0) and latched "plant process lost" from its record. This iteration cannot go on: the
      // operator is told now, not after 5 s of silence. (An earlier start's statuses all came before
      // this start's RUNNING: they are the same plant's, in the order it wrote them, or a dead one's.)
      const bool came_back_latched =
          ours_running && st.state == to_wire(PlantMode::Safe) && latched_reason(st.safe_reason);
      if (st.request_id != start.request_id && !came_back_latched) continue;
      if (st.state == to_wire(PlantMode::Homing)) last_heard = port_.now();
      if (st.state == to_wire(PlantMode::Running)) {
        ours_running = true;
        std::lock_guard<std::mutex> lock(mutex_);
        // The silence check counts from the start of running, not from the start request:
        // homing from an end stop takes 5.4 s, which read as "no state for 5 s" (seen in a test).
        if (!loop_.running) loop_.last_state = port_.now();
        loop_.running = true;
      }
      if (st.state == to_wire(PlantMode::Done) && st.iteration == k) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (core_.next_sample() == core_.samples()) return finish_iteration(k, t0);
        // Realtime: the plant ran every period, but the last states may have been skipped (it slept
        // through them) or still be on their way: 0.1 s for them, then the rest counts as skipped.
        if (realtime_ && done_seen < 0.0) done_seen = port_.now();
      }
      if (st.state == to_wire(PlantMode::Safe) && latched_reason(st.safe_reason)) {
        health_.fault(k, "iteration " + std::to_string(k) + ": the rig reports a latched fault (" +
                             safe_reason_name(st.safe_reason) +
                             "; pam-plant's log says which); waiting for an operator to inspect the rig and run "
                             "pamctl clear-fault");
        return wait_for_clear(k) ? Outcome::Rerun : std::optional<Outcome>{};
      }
      if (st.state == to_wire(PlantMode::Safe)) {
        if (st.safe_reason == to_wire(SafeReason::StateFault)) {
          health_.fault(k, "iteration " + std::to_string(k) + ": the plant state left its limits (diverged)");
          return Outcome::Diverged;
        }
        std::string answers;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          answers = std::to_string(loop_.answered) + " states answered, " + first_answer_text();
        }
        health_.fault(k, "iteration " + std::to_string(k) + ": the plant went safe (reason " +
                             std::to_string(st.safe_reason) + "); rerunning it (" + answers + ")");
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

// The plant is done and every sample was answered or skipped: the law's end-of-iteration pass and
// the metrics (under mutex_).
ControllerSession::Outcome ControllerSession::finish_iteration(std::uint32_t k, double t0) {
  loop_.active = false;
  metrics_ = core_.finish();
  const std::string skipped =
      core_.skipped() > 0 ? "; " + std::to_string(core_.skipped()) + " samples skipped (kept from the iteration before)"
                          : "";
  spdlog::info("iteration {} done in {:.2f} s: J = {:.4g}, max|e1| (t >= 2 s) = {:.4g}; {}{}", k, port_.now() - t0,
               metrics_.J, metrics_.max_abs_e1_after_settle, first_answer_text(), skipped);
  return Outcome::Done;
}

// How soon this start of the iteration answered its first state (under mutex_).
std::string ControllerSession::first_answer_text() const {
  if (loop_.first_delay < 0.0) return "no first answer";
  return "first answer " + std::to_string(std::lround(loop_.first_delay * 1e6)) + " us after its state";
}

// Adds sample n to the telemetry batch; sends the batch when full or at the iteration's end. The
// flat copy goes out on its own topic while someone reads it (looked up once per batch).
void ControllerSession::publish_telemetry(std::uint32_t k, std::uint64_t n, const sim::ControlSample& c) {
  if (batch_.count > 0 && batch_.iteration != k) batch_.count = 0;
  batch_.iteration = k;
  TelemetrySample& t = batch_.rows[batch_.count];
  t = TelemetrySample{};
  t.iteration = k;
  t.sample = n;
  t.row = c.row;
  const std::size_t w = core_.width();
  if (rho_col_ >= 0) t.rho = core_.current()[n * w + static_cast<std::size_t>(rho_col_)];
  if (varrho_col_ >= 0) t.varrho = core_.current()[n * w + static_cast<std::size_t>(varrho_col_)];
  t.fault = c.out.fault;
  t.clipped = c.valves.clipped;
  if (n == 0) flat_wanted_ = port_.telemetry_sample_readers() > 0;
  if (flat_wanted_) port_.send(t);
  ++batch_.count;
  if (batch_.count == kTelemetryRows || n + 1 == core_.samples()) {
    port_.send(batch_);
    batch_.count = 0;
    flat_wanted_ = port_.telemetry_sample_readers() > 0;
  }
}

// The controller's own summary: rows of committed iterations only (and, while its commit is under
// way, the iteration being committed), rewritten whole.
void ControllerSession::write_summary_row(std::uint32_t k) {
  metrics_.iteration = k;
  while (!rows_.empty() && rows_.back().iteration >= k) rows_.pop_back();
  rows_.push_back(metrics_);
  io::write_summary_csv(summary_path(), rows_);
}

void ControllerSession::drop_summary_row(std::uint32_t k) {
  if (rows_.empty() || rows_.back().iteration != k) return;
  rows_.pop_back();
  io::write_summary_csv(summary_path(), rows_);
}

void ControllerSession::publish_summary(std::uint32_t k) {
  metrics_.iteration = k;
  port_.send(metrics_);
  health_.event(k, "committed iteration " + std::to_string(k));
}

// After a restart, the rows written before it, up to the latest committed (good) iteration: a row
// written before a commit that did not happen is dropped.
void ControllerSession::read_summary(std::uint32_t committed) {
  rows_.clear();
  if (!std::filesystem::exists(summary_path())) return;
  try {
    rows_ = io::read_summary_csv(summary_path());
  } catch (const std::exception& ex) {
    spdlog::warn("ignoring {}: {}", summary_path(), ex.what());
    rows_.clear();
    return;
  }
  const std::size_t before = rows_.size();
  while (!rows_.empty() && rows_.back().iteration > committed) rows_.pop_back();
  if (rows_.size() != before) {
    spdlog::info("{}: {} row(s) after the latest committed iteration {} dropped", summary_path(), before - rows_.size(),
                 committed);
    io::write_summary_csv(summary_path(), rows_);
  }
}

}  // namespace pam::services
