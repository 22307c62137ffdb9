// services/common/wire: each of the 13 messages from the domain's type and back. Every field gets
// a value of its own, so a field written into its neighbour's setter (which a round trip alone
// would not see when the reading side makes the same swap) fails by the IDL's field name.
#include "services/common/wire.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "services/common/wire_enums.hpp"

namespace pam::services {
namespace {

TelemetrySample telemetry_sample(std::uint32_t iteration, std::uint64_t sample) {
  TelemetrySample s;
  s.iteration = iteration;
  s.sample = sample;
  const double b = 100.0 * static_cast<double>(sample);  // field i holds b + i: exact
  s.row = {b + 1, b + 2, b + 3, b + 4, b + 5, b + 6, b + 7, b + 8, b + 9, b + 10, b + 11, b + 12, b + 13, b + 14};
  s.rho = b + 15;
  s.varrho = b + 16;
  s.fault = sample % 2 == 1;
  s.clipped = sample % 3 == 1;
  return s;
}

void expect_same(const TelemetrySample& a, const TelemetrySample& b) {
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.sample, b.sample);
  const double* x = &a.row.t;
  const double* y = &b.row.t;
  for (int i = 0; i < 14; ++i) EXPECT_EQ(x[i], y[i]) << "TraceSample field " << i;
  EXPECT_EQ(a.rho, b.rho);
  EXPECT_EQ(a.varrho, b.varrho);
  EXPECT_EQ(a.fault, b.fault);
  EXPECT_EQ(a.clipped, b.clipped);
}

TEST(Wire, ATelemetryRowAndItsFlatFormKeepEveryFieldByName) {
  const TelemetrySample s = telemetry_sample(3, 1);
  msg::TelemetryRow r;
  wire::to_wire(s, r);
  EXPECT_EQ(r.sample(), 1u);
  EXPECT_EQ(r.t(), 101.0);
  EXPECT_EQ(r.x1(), 102.0);
  EXPECT_EQ(r.x2(), 103.0);
  EXPECT_EQ(r.x1d(), 104.0);
  EXPECT_EQ(r.x2d(), 105.0);
  EXPECT_EQ(r.e1(), 106.0);
  EXPECT_EQ(r.e2(), 107.0);
  EXPECT_EQ(r.s(), 108.0);
  EXPECT_EQ(r.s_phi(), 109.0);
  EXPECT_EQ(r.u1(), 110.0);
  EXPECT_EQ(r.u2(), 111.0);
  EXPECT_EQ(r.u(), 112.0);
  EXPECT_EQ(r.u_l(), 113.0);
  EXPECT_EQ(r.u_r(), 114.0);
  EXPECT_EQ(r.rho(), 115.0);
  EXPECT_EQ(r.varrho(), 116.0);
  EXPECT_TRUE(r.fault());
  EXPECT_TRUE(r.clipped());
  expect_same(wire::from_wire(3, r), s);

  msg::TelemetrySample f;
  wire::to_flat(s, f);
  EXPECT_EQ(f.iteration(), 3u);
  EXPECT_EQ(f.u_r(), 114.0);
  EXPECT_EQ(f.varrho(), 116.0);
  expect_same(wire::from_flat(f), s);
}

TEST(Wire, ATelemetryBatchWritesItsCountOfRowsAndNeverMoreThanTheIdlHolds) {
  TelemetryBatch b;
  b.iteration = 4;
  b.count = 3;
  for (std::size_t i = 0; i < kTelemetryRows; ++i) b.rows[i] = telemetry_sample(4, 10 + i);
  msg::ControllerTelemetry m;
  wire::to_wire(b, m);
  EXPECT_EQ(m.iteration(), 4u);
  EXPECT_EQ(m.count(), 3u);
  std::vector<TelemetrySample> back;
  wire::for_each_sample(m, [&](const TelemetrySample& s) { back.push_back(s); });
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) expect_same(back[i], b.rows[i]);

  b.count = kTelemetryRows + 5;  // a count past the array: cut to TELEMETRY_ROWS
  wire::to_wire(b, m);
  EXPECT_EQ(m.count(), msg::TELEMETRY_ROWS);
  EXPECT_EQ(m.rows()[kTelemetryRows - 1].sample(), 10 + kTelemetryRows - 1);
}

TEST(Wire, IterationSummaryKeepsEveryMetricByName) {
  math::IterationMetrics r;
  r.iteration = 7;
  r.J = 0.5;
  r.constraint_ok = false;
  r.theorem_bound_ok = true;
  r.max_abs_e1 = 0.25;
  r.max_abs_e1_after_settle = 0.125;
  r.rms_e1 = 0.0625;
  r.max_abs_u = 3.5;
  r.rms_u = 1.75;
  r.valve_clipped_samples = 11;
  r.samples = 20000;
  const msg::IterationSummary m = wire::to_wire(r);
  EXPECT_EQ(m.iteration(), 7u);
  EXPECT_EQ(m.J(), 0.5);
  EXPECT_FALSE(m.constraint_ok());
  EXPECT_TRUE(m.theorem_bound_ok());
  EXPECT_EQ(m.max_abs_e1(), 0.25);
  EXPECT_EQ(m.max_abs_e1_after_2s(), 0.125);
  EXPECT_EQ(m.rms_e1(), 0.0625);
  EXPECT_EQ(m.max_abs_u(), 3.5);
  EXPECT_EQ(m.rms_u(), 1.75);
  EXPECT_EQ(m.valve_clipped_samples(), 11u);
  EXPECT_EQ(m.samples(), 20000u);
  const math::IterationMetrics back = wire::from_wire(m);
  EXPECT_EQ(back.iteration, 7u);
  EXPECT_EQ(back.max_abs_e1_after_settle, 0.125);
  EXPECT_EQ(back.rms_u, 1.75);
  EXPECT_FALSE(back.constraint_ok);
  EXPECT_EQ(back.samples, 20000u);
}

TEST(Wire, PlantStateAndValveCommandKeepEveryFieldByName) {
  const PlantSample s{5, 123, 0.0123, 0.5, -1.5, to_wire(StateFlag::X2Estimated)};
  msg::PlantState m;
  wire::to_wire(s, m);
  EXPECT_EQ(m.iteration(), 5u);
  EXPECT_EQ(m.sample(), 123u);
  EXPECT_EQ(m.t(), 0.0123);
  EXPECT_EQ(m.x1(), 0.5);
  EXPECT_EQ(m.x2(), -1.5);
  EXPECT_EQ(m.flags(), msg::STATE_X2_ESTIMATED);
  const PlantSample p = wire::from_wire(m);
  EXPECT_EQ(p.iteration, 5u);
  EXPECT_EQ(p.sample, 123u);
  EXPECT_EQ(p.t, 0.0123);
  EXPECT_EQ(p.x1, 0.5);
  EXPECT_EQ(p.x2, -1.5);
  EXPECT_EQ(p.flags, msg::STATE_X2_ESTIMATED);

  const ValveCommandView c{99, 5, 124, 1.25, 2.5, 3.75};
  msg::ValveCommand v;
  wire::to_wire(c, v);
  EXPECT_EQ(v.session(), 99u);
  EXPECT_EQ(v.iteration(), 5u);
  EXPECT_EQ(v.sample(), 124u);
  EXPECT_EQ(v.u(), 1.25);
  EXPECT_EQ(v.u_l(), 2.5);
  EXPECT_EQ(v.u_r(), 3.75);
  const ValveCommandView w = wire::from_wire(v);
  EXPECT_EQ(w.session, 99u);
  EXPECT_EQ(w.sample, 124u);
  EXPECT_EQ(w.u_l, 2.5);
  EXPECT_EQ(w.u_r, 3.75);
}

TEST(Wire, TrialAndOperatorCommandsAndTrialStatusKeepEveryFieldByName) {
  const msg::TrialCommand t = wire::to_wire(TrialRequest{41, to_wire(TrialAction::Start), 6, 77});
  EXPECT_EQ(t.request_id(), 41u);
  EXPECT_EQ(t.action(), msg::TRIAL_START);
  EXPECT_EQ(t.iteration(), 6u);
  EXPECT_EQ(t.seed(), 77u);
  const TrialRequest tr = wire::from_wire(t);
  EXPECT_EQ(tr.request_id, 41u);
  EXPECT_EQ(tr.action, msg::TRIAL_START);
  EXPECT_EQ(tr.iteration, 6u);
  EXPECT_EQ(tr.seed, 77u);

  const msg::OperatorCommand o = wire::to_wire(OperatorRequest{42, to_wire(OperatorAction::ClearFault)});
  EXPECT_EQ(o.request_id(), 42u);
  EXPECT_EQ(o.action(), msg::OPERATOR_CLEAR_FAULT);
  EXPECT_EQ(wire::from_wire(o).request_id, 42u);

  PlantView v;
  v.state = to_wire(PlantMode::Safe);
  v.iteration = 8;
  v.samples_done = 100;
  v.samples_total = 200;
  v.late = 1;
  v.dropped = 2;
  v.safe_events = 3;
  v.clipped = 4;
  v.safe_reason = to_wire(SafeReason::RigFault);
  v.request_id = 43;
  const msg::TrialStatus s = wire::to_wire(v);
  EXPECT_EQ(s.state(), msg::PLANT_SAFE);
  EXPECT_EQ(s.iteration(), 8u);
  EXPECT_EQ(s.samples_done(), 100u);
  EXPECT_EQ(s.samples_total(), 200u);
  EXPECT_EQ(s.late_commands(), 1u);
  EXPECT_EQ(s.dropped_commands(), 2u);
  EXPECT_EQ(s.safe_events(), 3u);
  EXPECT_EQ(s.valve_clipped(), 4u);
  EXPECT_EQ(s.safe_reason(), msg::SAFE_RIG_FAULT);
  EXPECT_EQ(s.request_id(), 43u);
  const PlantView b = wire::from_wire(s);
  EXPECT_EQ(b.late, 1u);
  EXPECT_EQ(b.dropped, 2u);
  EXPECT_EQ(b.safe_events, 3u);
  EXPECT_EQ(b.clipped, 4u);
  EXPECT_EQ(b.request_id, 43u);
}

TEST(Wire, StoreStatusAndHealthCutTheirStringsToTheIdlBounds) {
  StoreView v;
  v.database = std::string(300, 'd');
  v.lineages = 2;
  v.lineage_id = 3;
  v.latest_iteration = 4;
  v.latest_bytes = 5;
  v.commits = 6;
  v.rejected_chunks = 7;
  v.latest_checksum = 8;
  v.quarantined = 9;
  const msg::StoreStatus s = wire::to_wire(v);
  EXPECT_EQ(s.database().size(), 255u);
  EXPECT_EQ(s.lineages(), 2u);
  EXPECT_EQ(s.lineage_id(), 3u);
  EXPECT_EQ(s.latest_iteration(), 4u);
  EXPECT_EQ(s.latest_bytes(), 5u);
  EXPECT_EQ(s.commits(), 6u);
  EXPECT_EQ(s.rejected_chunks(), 7u);
  EXPECT_EQ(s.latest_checksum(), 8u);
  EXPECT_EQ(s.quarantined(), 9u);
  const StoreView b = wire::from_wire(s);
  EXPECT_EQ(b.database, std::string(255, 'd'));
  EXPECT_EQ(b.latest_bytes, 5u);
  EXPECT_EQ(b.latest_checksum, 8u);
  EXPECT_EQ(b.quarantined, 9u);

  const msg::Health h =
      wire::to_wire(HealthView{std::string(40, 's'), 1234, to_wire(HealthKind::Fault), 10, std::string(300, 'm')});
  EXPECT_EQ(h.service().size(), 32u);
  EXPECT_EQ(h.pid(), 1234u);
  EXPECT_EQ(h.kind(), msg::HEALTH_FAULT);
  EXPECT_EQ(h.iteration(), 10u);
  EXPECT_EQ(h.message().size(), 255u);
  const HealthView hb = wire::from_wire(h);
  EXPECT_EQ(hb.pid, 1234u);
  EXPECT_EQ(hb.iteration, 10u);
  EXPECT_EQ(hb.message, std::string(255, 'm'));
}

TEST(Wire, MemoryRequestAndReplyKeepEveryFieldAndCutTheirStrings) {
  MemoryRequestView r;
  r.request_id = 1;
  r.kind = to_wire(MemoryRequestKind::Commit);
  r.law = std::string(70, 'l');
  r.config_hash = "0123456789abcdef0123456789abcdefXX";
  r.width = 2;
  r.samples = 3;
  r.lineage_id = 4;
  r.iteration = 5;
  r.transfer_id = 6;
  r.checksum = 7;
  r.former_config_hash = "former";
  const msg::MemoryRequest m = wire::to_wire(r);
  EXPECT_EQ(m.request_id(), 1u);
  EXPECT_EQ(m.kind(), msg::MEM_COMMIT);
  EXPECT_EQ(m.law().size(), 64u);
  EXPECT_EQ(m.config_hash().to_string(), "0123456789abcdef0123456789abcdef");
  EXPECT_EQ(m.width(), 2u);
  EXPECT_EQ(m.samples(), 3u);
  EXPECT_EQ(m.lineage_id(), 4u);
  EXPECT_EQ(m.iteration(), 5u);
  EXPECT_EQ(m.transfer_id(), 6u);
  EXPECT_EQ(m.checksum(), 7u);
  EXPECT_EQ(m.former_config_hash().to_string(), "former");
  const MemoryRequestView b = wire::from_wire(m);
  EXPECT_EQ(b.width, 2u);
  EXPECT_EQ(b.samples, 3u);
  EXPECT_EQ(b.transfer_id, 6u);
  EXPECT_EQ(b.former_config_hash, "former");

  const msg::MemoryReply p = wire::to_wire(21, Reply{true, std::string(300, 'e'), 22, 23, 24, 25, true});
  EXPECT_EQ(p.request_id(), 21u);
  EXPECT_TRUE(p.ok());
  EXPECT_EQ(p.error().size(), 255u);
  EXPECT_EQ(p.lineage_id(), 22u);
  EXPECT_EQ(p.iteration(), 23u);
  EXPECT_EQ(p.transfer_id(), 24u);
  EXPECT_EQ(p.checksum(), 25u);
  EXPECT_TRUE(p.fatal());
  const Reply pb = wire::from_wire(p);
  EXPECT_EQ(pb.lineage_id, 22u);
  EXPECT_EQ(pb.iteration, 23u);
  EXPECT_EQ(pb.transfer_id, 24u);
  EXPECT_EQ(pb.checksum, 25u);
  EXPECT_TRUE(pb.fatal);
}

TEST(Wire, AChunkKeepsItsHeaderAndDataAndNeverCopiesPastTheIdlArray) {
  std::vector<double> data(kChunkDoubles + 10);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = 0.5 * static_cast<double>(i);
  Chunk c{1, 2, 3, 4, 5, 3, 6, 7, data.data(), static_cast<std::uint32_t>(data.size())};
  msg::ProfileChunk m;
  wire::to_wire(c, m);
  EXPECT_EQ(m.lineage_id(), 1u);
  EXPECT_EQ(m.iteration(), 2u);
  EXPECT_EQ(m.transfer_id(), 3u);
  EXPECT_EQ(m.chunk(), 4u);
  EXPECT_EQ(m.chunks(), 5u);
  EXPECT_EQ(m.count(), 3u);
  EXPECT_EQ(m.offset(), 6u);
  EXPECT_EQ(m.checksum(), 7u);
  EXPECT_EQ(m.data()[2], 1.0);
  const Chunk v = wire::view(m);
  EXPECT_EQ(v.count, 3u);
  EXPECT_EQ(v.offset, 6u);
  EXPECT_EQ(v.capacity, msg::CHUNK_DOUBLES);
  EXPECT_EQ(v.data, m.data().data());

  c.count = static_cast<std::uint32_t>(data.size());  // more than the message holds: cut
  wire::to_wire(c, m);
  EXPECT_EQ(m.count(), msg::CHUNK_DOUBLES);
  EXPECT_EQ(m.data()[kChunkDoubles - 1], 0.5 * static_cast<double>(kChunkDoubles - 1));
}

}  // namespace
}  // namespace pam::services
