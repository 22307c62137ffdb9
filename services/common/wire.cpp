#include "services/common/wire.hpp"

#include <algorithm>

#include "services/common/wire_enums.hpp"
#include "util/fnv1a.hpp"

namespace pam::services {

// The domain's numbers are the IDL's: a change of either breaks the build here, not a dashboard.
static_assert(to_wire(PlantMode::Idle) == msg::PLANT_IDLE && to_wire(PlantMode::Running) == msg::PLANT_RUNNING &&
              to_wire(PlantMode::Done) == msg::PLANT_DONE && to_wire(PlantMode::Safe) == msg::PLANT_SAFE &&
              to_wire(PlantMode::Finished) == msg::PLANT_FINISHED && to_wire(PlantMode::Homing) == msg::PLANT_HOMING);
static_assert(to_wire(SafeReason::None) == msg::SAFE_NONE && to_wire(SafeReason::Watchdog) == msg::SAFE_WATCHDOG &&
              to_wire(SafeReason::StateFault) == msg::SAFE_STATE_FAULT &&
              to_wire(SafeReason::Aborted) == msg::SAFE_ABORTED &&
              to_wire(SafeReason::RigFault) == msg::SAFE_RIG_FAULT &&
              to_wire(SafeReason::ProcessLost) == msg::SAFE_PROCESS_LOST && latched_reason(msg::SAFE_RIG_FAULT) &&
              latched_reason(msg::SAFE_PROCESS_LOST));
static_assert(to_wire(HealthKind::Alive) == msg::HEALTH_ALIVE && to_wire(HealthKind::Event) == msg::HEALTH_EVENT &&
              to_wire(HealthKind::Fault) == msg::HEALTH_FAULT);
static_assert(to_wire(TrialAction::Start) == msg::TRIAL_START && to_wire(TrialAction::Abort) == msg::TRIAL_ABORT &&
              to_wire(TrialAction::Finish) == msg::TRIAL_FINISH);
static_assert(to_wire(OperatorAction::ClearFault) == msg::OPERATOR_CLEAR_FAULT);
static_assert(kChunkDoubles == msg::CHUNK_DOUBLES);
static_assert(kTelemetryRows == msg::TELEMETRY_ROWS);
static_assert(to_wire(StateFlag::SafeOutput) == msg::STATE_SAFE_OUTPUT &&
              to_wire(StateFlag::SensorFault) == msg::STATE_SENSOR_FAULT &&
              to_wire(StateFlag::X2Estimated) == msg::STATE_X2_ESTIMATED);
static_assert(to_wire(MemoryRequestKind::Open) == msg::MEM_OPEN &&
              to_wire(MemoryRequestKind::LoadLatest) == msg::MEM_LOAD_LATEST &&
              to_wire(MemoryRequestKind::Load) == msg::MEM_LOAD &&
              to_wire(MemoryRequestKind::Commit) == msg::MEM_COMMIT);

}  // namespace pam::services

namespace pam::services::wire {

namespace {

// The fields a TelemetryRow and the flat TelemetrySample share (same names, same setters).
template <typename Row>
void fill_row(const TelemetrySample& s, Row& t) noexcept {
  const sim::TraceSample& r = s.row;
  t.sample(s.sample);
  t.t(r.t);
  t.x1(r.x1);
  t.x2(r.x2);
  t.x1d(r.x1d);
  t.x2d(r.x2d);
  t.e1(r.e1);
  t.e2(r.e2);
  t.s(r.s);
  t.s_phi(r.s_phi);
  t.u1(r.u1);
  t.u2(r.u2);
  t.u(r.u);
  t.u_l(r.u_l);
  t.u_r(r.u_r);
  t.rho(s.rho);
  t.varrho(s.varrho);
  t.fault(s.fault);
  t.clipped(s.clipped);
}

template <typename Row>
TelemetrySample read_row(std::uint32_t iteration, const Row& x) noexcept {
  TelemetrySample s;
  s.iteration = iteration;
  s.sample = x.sample();
  s.row = {x.t(), x.x1(),    x.x2(), x.x1d(), x.x2d(), x.e1(),  x.e2(),
           x.s(), x.s_phi(), x.u1(), x.u2(),  x.u(),   x.u_l(), x.u_r()};
  s.rho = x.rho();
  s.varrho = x.varrho();
  s.fault = x.fault();
  s.clipped = x.clipped();
  return s;
}

}  // namespace

void to_wire(const TelemetrySample& s, msg::TelemetryRow& t) noexcept { fill_row(s, t); }

TelemetrySample from_wire(std::uint32_t iteration, const msg::TelemetryRow& x) noexcept {
  return read_row(iteration, x);
}

void to_flat(const TelemetrySample& s, msg::TelemetrySample& f) noexcept {
  f.iteration(s.iteration);
  fill_row(s, f);
}

TelemetrySample from_flat(const msg::TelemetrySample& f) noexcept { return read_row(f.iteration(), f); }

msg::IterationSummary to_wire(const math::IterationMetrics& r) noexcept {
  msg::IterationSummary m;
  m.iteration(r.iteration);
  m.J(r.J);
  m.constraint_ok(r.constraint_ok);
  m.theorem_bound_ok(r.theorem_bound_ok);
  m.max_abs_e1(r.max_abs_e1);
  m.max_abs_e1_after_2s(r.max_abs_e1_after_settle);
  m.rms_e1(r.rms_e1);
  m.max_abs_u(r.max_abs_u);
  m.rms_u(r.rms_u);
  m.valve_clipped_samples(r.valve_clipped_samples);
  m.samples(r.samples);
  return m;
}

math::IterationMetrics from_wire(const msg::IterationSummary& m) noexcept {
  math::IterationMetrics r;
  r.iteration = m.iteration();
  r.J = m.J();
  r.constraint_ok = m.constraint_ok();
  r.theorem_bound_ok = m.theorem_bound_ok();
  r.max_abs_e1 = m.max_abs_e1();
  r.max_abs_e1_after_settle = m.max_abs_e1_after_2s();
  r.rms_e1 = m.rms_e1();
  r.max_abs_u = m.max_abs_u();
  r.rms_u = m.rms_u();
  r.valve_clipped_samples = m.valve_clipped_samples();
  r.samples = m.samples();
  return r;
}

msg::TrialStatus to_wire(const PlantView& v) noexcept {
  msg::TrialStatus s;
  s.request_id(v.request_id);
  s.state(v.state);
  s.iteration(v.iteration);
  s.samples_done(v.samples_done);
  s.samples_total(v.samples_total);
  s.late_commands(v.late);
  s.dropped_commands(v.dropped);
  s.safe_events(v.safe_events);
  s.valve_clipped(v.clipped);
  s.safe_reason(v.safe_reason);
  return s;
}

PlantView from_wire(const msg::TrialStatus& s) noexcept {
  PlantView v;
  v.state = s.state();
  v.iteration = s.iteration();
  v.samples_done = s.samples_done();
  v.samples_total = s.samples_total();
  v.late = s.late_commands();
  v.dropped = s.dropped_commands();
  v.safe_events = s.safe_events();
  v.clipped = s.valve_clipped();
  v.safe_reason = s.safe_reason();
  v.request_id = s.request_id();
  return v;
}

msg::StoreStatus to_wire(const StoreView& v) {
  msg::StoreStatus s;
  s.database(v.database.substr(0, 255));
  s.lineages(v.lineages);
  s.lineage_id(v.lineage_id);
  s.latest_iteration(v.latest_iteration);
  s.latest_checksum(v.latest_checksum);
  s.latest_bytes(v.latest_bytes);
  s.commits(v.commits);
  s.rejected_chunks(v.rejected_chunks);
  s.quarantined(v.quarantined);
  return s;
}

StoreView from_wire(const msg::StoreStatus& s) {
  StoreView v;
  v.database = s.database().to_string();
  v.lineages = s.lineages();
  v.lineage_id = s.lineage_id();
  v.latest_iteration = s.latest_iteration();
  v.latest_bytes = s.latest_bytes();
  v.commits = s.commits();
  v.rejected_chunks = s.rejected_chunks();
  v.latest_checksum = s.latest_checksum();
  v.quarantined = s.quarantined();
  return v;
}

msg::Health to_wire(const HealthView& v) {
  msg::Health h;
  h.service(v.service.substr(0, 32));
  h.pid(v.pid);
  h.kind(v.kind);
  h.iteration(v.iteration);
  h.message(v.message.substr(0, 255));
  return h;
}

HealthView from_wire(const msg::Health& h) {
  return {h.service().to_string(), h.pid(), h.kind(), h.iteration(), h.message().to_string()};
}

msg::MemoryReply to_wire(std::uint64_t request_id, const Reply& r) {
  msg::MemoryReply m;
  m.request_id(request_id);
  m.ok(r.ok);
  m.error(r.error.substr(0, 255));
  m.lineage_id(r.lineage_id);
  m.iteration(r.iteration);
  m.transfer_id(r.transfer_id);
  m.checksum(r.checksum);
  m.fatal(r.fatal);
  return m;
}

Reply from_wire(const msg::MemoryReply& m) {
  return {m.ok(), m.error().to_string(), m.lineage_id(), m.iteration(), m.transfer_id(), m.checksum(), m.fatal()};
}

msg::MemoryRequest to_wire(const MemoryRequestView& r) {
  msg::MemoryRequest m;
  m.request_id(r.request_id);
  m.kind(r.kind);
  m.law(r.law.substr(0, 64));
  m.config_hash(r.config_hash.substr(0, 32));
  m.width(r.width);
  m.samples(r.samples);
  m.lineage_id(r.lineage_id);
  m.iteration(r.iteration);
  m.transfer_id(r.transfer_id);
  m.checksum(r.checksum);
  m.former_config_hash(r.former_config_hash.substr(0, 32));
  return m;
}

MemoryRequestView from_wire(const msg::MemoryRequest& m) {
  return {m.request_id(),
          m.kind(),
          m.law().to_string(),
          m.config_hash().to_string(),
          m.width(),
          m.samples(),
          m.lineage_id(),
          m.iteration(),
          m.transfer_id(),
          m.checksum(),
          m.former_config_hash().to_string()};
}

void to_wire(const TelemetryBatch& b, msg::ControllerTelemetry& out) noexcept {
  const std::size_t n = std::min<std::size_t>(b.count, msg::TELEMETRY_ROWS);
  out.iteration(b.iteration);
  out.count(static_cast<std::uint32_t>(n));
  for (std::size_t i = 0; i < n; ++i) fill_row(b.rows[i], out.rows()[i]);
}

void for_each_sample(const msg::ControllerTelemetry& t, const std::function<void(const TelemetrySample&)>& fn) {
  for (std::uint32_t i = 0; i < t.count() && i < msg::TELEMETRY_ROWS; ++i) fn(from_wire(t.iteration(), t.rows()[i]));
}

void to_wire(const PlantSample& s, msg::PlantState& out) noexcept {
  out.iteration(s.iteration);
  out.sample(s.sample);
  out.t(s.t);
  out.x1(s.x1);
  out.x2(s.x2);
  out.flags(s.flags);
}

PlantSample from_wire(const msg::PlantState& m) noexcept {
  return {m.iteration(), m.sample(), m.t(), m.x1(), m.x2(), m.flags()};
}

void to_wire(const ValveCommandView& c, msg::ValveCommand& out) noexcept {
  out.session(c.session);
  out.iteration(c.iteration);
  out.sample(c.sample);
  out.u(c.u);
  out.u_l(c.u_l);
  out.u_r(c.u_r);
}

ValveCommandView from_wire(const msg::ValveCommand& m) noexcept {
  return {m.session(), m.iteration(), m.sample(), m.u(), m.u_l(), m.u_r()};
}

msg::TrialCommand to_wire(const TrialRequest& r) noexcept {
  msg::TrialCommand m;
  m.request_id(r.request_id);
  m.action(r.action);
  m.iteration(r.iteration);
  m.seed(r.seed);
  return m;
}

TrialRequest from_wire(const msg::TrialCommand& m) noexcept {
  return {m.request_id(), m.action(), m.iteration(), m.seed()};
}

msg::OperatorCommand to_wire(const OperatorRequest& r) noexcept {
  msg::OperatorCommand m;
  m.request_id(r.request_id);
  m.action(r.action);
  return m;
}

OperatorRequest from_wire(const msg::OperatorCommand& m) noexcept { return {m.request_id(), m.action()}; }

Chunk view(const msg::ProfileChunk& c) noexcept {
  return {c.lineage_id(), c.iteration(), c.transfer_id(), c.chunk(),       c.chunks(),
          c.count(),      c.offset(),    c.checksum(),    c.data().data(), msg::CHUNK_DOUBLES};
}

void to_wire(const Chunk& c, msg::ProfileChunk& out) noexcept {
  out.lineage_id(c.lineage_id);
  out.iteration(c.iteration);
  out.transfer_id(c.transfer_id);
  out.chunk(c.chunk);
  out.chunks(c.chunks);
  const std::uint32_t count = std::min<std::uint32_t>(c.count, msg::CHUNK_DOUBLES);
  out.count(count);
  out.offset(c.offset);
  out.checksum(c.checksum);
  if (count > 0) std::copy(c.data, c.data + count, out.data().begin());
}

std::size_t chunk_count(std::size_t size) noexcept { return services::chunk_count(size); }

void fill_chunk(msg::ProfileChunk& c, std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                const std::vector<double>& data, std::size_t i) {
  to_wire(chunk_of(lineage_id, iteration, transfer_id, data, i), c);
}

bool send_profile(const std::function<bool(const msg::ProfileChunk&)>& write, const std::function<void()>& pause,
                  std::uint64_t lineage_id, std::uint32_t iteration, std::uint64_t transfer_id,
                  const std::vector<double>& data) {
  msg::ProfileChunk m;
  return services::send_profile(
      [&](const Chunk& c) {
        to_wire(c, m);
        return write(m);
      },
      pause, lineage_id, iteration, transfer_id, data);
}

}  // namespace pam::services::wire
