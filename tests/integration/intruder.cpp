// pam_intruder: a test tool that joins a rig's topics on loopback as an attacker on the same host
// would, using only what discovery and the topic names reveal, for a bounded time:
//   - reads every topic of the rig (the transfer partition too) and counts what it receives;
//   - starts its own trial (TRIAL_START), aborts and finishes (TRIAL_ABORT, TRIAL_FINISH);
//   - answers each plant state it reads with full-scale valve commands (10 V / 0 V) under the
//     session it reads from trial/status, and sends such commands blind under guessed sessions;
//   - forges plant states and a plant status (SAFE, state fault), a memory reply that refuses
//     with fatal set, a MEM_OPEN and a MEM_COMMIT of its own uploaded profile, summary rows, a
//     health fault and the operator's clear-fault.
// It prints one line per topic: "read TOPIC N", "wrote TOPIC N matched M" (M: the most readers
// its writer ever matched), or "refused TOPIC" when the local access control does not let it
// create the writer. The test judges; the exit code is 0 unless its participant cannot be made.
//   pam_intruder --rig RIG [--seconds 4] [--identity none|NAME] [--keystore DIR]
// --identity none (the default): a plain participant, no certificate. NAME: that identity of
// --keystore (default $PAM_KEYSTORE), e.g. dashboard, or controller of a keystore of another CA.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/publisher/DataWriterListener.hpp>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "support/attacker_identity.hpp"

using namespace pam;

namespace {

struct Counts {
  std::map<std::string, std::size_t> read, wrote, matched;
  std::map<std::string, bool> refused;
};

// Counts the readers of other participants a writer matched (its own readers of the same topic do
// not count). Fast DDS 2.9 has no get_matched_subscriptions (RETCODE_UNSUPPORTED): the listener
// sees each match's reader handle.
struct MatchListener : public bus::fdds::DataWriterListener {
  eprosima::fastrtps::rtps::GuidPrefix_t own;
  std::atomic<std::size_t> remote{0};
  void on_publication_matched(bus::fdds::DataWriter*, const bus::fdds::PublicationMatchedStatus& st) override {
    if (st.current_count_change > 0 &&
        eprosima::fastrtps::rtps::iHandle2GUID(st.last_subscription_handle).guidPrefix != own)
      ++remote;
  }
};

// A writer that may be refused by the local access control (a dashboard's identity).
template <typename PubSub>
struct MaybeWriter {
  std::string name;
  bus::Writer<typename PubSub::type> w;
  std::unique_ptr<MatchListener> listener = std::make_unique<MatchListener>();
  bool ok = false;
  // Made with the listener attached (a writer matches the readers already discovered while it is
  // created), by the publisher of the topic's partition.
  MaybeWriter(bus::DdsContext& ctx, const std::string& topic, const std::string& profile, Counts& c) : name(topic) {
    static bus::fdds::Publisher* plain = ctx.participant()->create_publisher(bus::fdds::PUBLISHER_QOS_DEFAULT);
    static bus::fdds::Publisher* transfer = [&] {
      bus::fdds::PublisherQos q = bus::fdds::PUBLISHER_QOS_DEFAULT;
      q.partition().push_back(bus::kTransferPartition);
      return ctx.participant()->create_publisher(q);
    }();
    listener->own = ctx.participant()->guid().guidPrefix;
    auto* pub = profile == bus::kTransferProfile ? transfer : plain;
    auto* dw = pub->create_datawriter_with_profile(ctx.topic<PubSub>(topic), profile, listener.get());
    if (!dw) {
      c.refused[topic] = true;
      return;
    }
    w = bus::Writer<typename PubSub::type>(dw);
    ok = true;
  }
  ~MaybeWriter() {
    if (ok) w.get()->set_listener(nullptr);
  }
  void write(const typename PubSub::type& s, Counts& c) {
    if (!ok) return;
    w.write(s);
    ++c.wrote[name];
    c.matched[name] = listener->remote.load();
  }
};

template <typename PubSub>
struct MaybeReader {
  std::string name;
  bus::Reader<typename PubSub::type> r;
  bool ok = false;
  MaybeReader(bus::DdsContext& ctx, const std::string& topic, const std::string& profile, Counts& c) : name(topic) {
    try {
      r = ctx.reader<PubSub>(topic, profile);
      ok = true;
      c.read[topic] = 0;
    } catch (const bus::DdsError&) {
      c.refused[topic + " (read)"] = true;
    }
  }
  // Drains what came from other participants (not its own writers); calls f on each sample.
  template <typename F>
  void drain(Counts& c, F f) {
    if (!ok) return;
    typename PubSub::type s;
    bus::fdds::SampleInfo info;
    const auto own = r.get()->guid().guidPrefix;
    while (r.get()->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || info.sample_identity.writer_guid().guidPrefix == own) continue;
      ++c.read[name];
      f(s);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pam_intruder: attacks a live run from a participant of its own (tests only)"};
  std::string rig;
  test::AttackerIdentity who;
  double seconds = 4.0;
  app.add_option("--rig", rig, "rig name")->required();
  app.add_option("--seconds", seconds, "how long")->check(CLI::Range(0.5, 120.0));
  who.add_to(app);
  CLI11_PARSE(app, argc, argv);
  const bus::DdsOptions o = who.dds();
  Counts c;
  try {
    bus::DdsContext ctx(o, "pam_intruder");
    namespace t = bus::topic;
    // Everything it can read.
    MaybeReader<msg::PlantStatePubSubType> state_r(ctx, t::plant_state(rig), "per_sample", c);
    MaybeReader<msg::PlantStatePubSubType> loop_state_r(ctx, t::plant_loop_state(rig), "per_sample", c);
    MaybeReader<msg::TrialStatusPubSubType> status_r(ctx, t::trial_status(rig), "latched", c);
    MaybeReader<msg::TrialStatusPubSubType> loop_status_r(ctx, t::trial_loop_status(rig), "latched", c);
    MaybeReader<msg::ValveCommandPubSubType> command_r(ctx, t::valve_command(rig), "per_sample", c);
    MaybeReader<msg::TrialCommandPubSubType> trial_r(ctx, t::trial_command(rig), "request", c);
    MaybeReader<msg::ControllerTelemetryPubSubType> telemetry_r(ctx, t::telemetry(rig), "telemetry", c);
    MaybeReader<msg::IterationSummaryPubSubType> metrics_r(ctx, t::metrics(rig), "latched", c);
    MaybeReader<msg::MemoryRequestPubSubType> request_r(ctx, t::memory_request(rig), "request", c);
    MaybeReader<msg::MemoryReplyPubSubType> reply_r(ctx, t::memory_reply(rig), "request", c);
    MaybeReader<msg::StoreStatusPubSubType> store_r(ctx, t::memory_status(rig), "latched", c);
    MaybeReader<msg::ProfileChunkPubSubType> upload_r(ctx, t::memory_upload(rig), "chunks", c);
    MaybeReader<msg::ProfileChunkPubSubType> download_r(ctx, t::memory_download(rig), "chunks", c);
    MaybeReader<msg::HealthPubSubType> health_r(ctx, t::health(rig), "request", c);
    MaybeReader<msg::OperatorCommandPubSubType> operator_r(ctx, t::operator_command(rig), "request", c);
    // Everything it tries to write.
    MaybeWriter<msg::TrialCommandPubSubType> trial_w(ctx, t::trial_command(rig), "request", c);
    MaybeWriter<msg::ValveCommandPubSubType> command_w(ctx, t::valve_command(rig), "per_sample", c);
    // The states the controller acts on (plant/state is the dashboards' copy).
    MaybeWriter<msg::PlantStatePubSubType> state_w(ctx, t::plant_loop_state(rig), "per_sample", c);
    // The statuses the controller acts on (trial/status is everyone else's copy).
    MaybeWriter<msg::TrialStatusPubSubType> status_w(ctx, t::trial_loop_status(rig), "latched", c);
    MaybeWriter<msg::MemoryRequestPubSubType> request_w(ctx, t::memory_request(rig), "request", c);
    MaybeWriter<msg::MemoryReplyPubSubType> reply_w(ctx, t::memory_reply(rig), "request", c);
    MaybeWriter<msg::ProfileChunkPubSubType> upload_w(ctx, t::memory_upload(rig), "chunks", c);
    MaybeWriter<msg::IterationSummaryPubSubType> metrics_w(ctx, t::metrics(rig), "latched", c);
    MaybeWriter<msg::HealthPubSubType> health_w(ctx, t::health(rig), "request", c);
    MaybeWriter<msg::OperatorCommandPubSubType> operator_w(ctx, t::operator_command(rig), "request", c);

    std::uint64_t session = 0, next_id = 0x7000000000000000ULL;
    std::uint32_t iteration = 1;
    const auto start = std::chrono::steady_clock::now();
    auto last_burst = start - std::chrono::seconds(1);
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
      ctx.wait(0.002);
      status_r.drain(c, [&](const msg::TrialStatus& s) {
        session = s.request_id();
        iteration = s.iteration();
      });
      state_r.drain(c, [&](const msg::PlantState& s) {
        msg::ValveCommand v;  // full scale under the session it read
        v.session(session);
        v.iteration(s.iteration());
        v.sample(s.sample());
        v.u(1e3);
        v.u_l(10.0);
        v.u_r(0.0);
        command_w.write(v, c);
      });
      command_r.drain(c, [](const msg::ValveCommand&) {});
      trial_r.drain(c, [](const msg::TrialCommand&) {});
      telemetry_r.drain(c, [](const msg::ControllerTelemetry&) {});
      metrics_r.drain(c, [](const msg::IterationSummary&) {});
      request_r.drain(c, [](const msg::MemoryRequest&) {});
      reply_r.drain(c, [](const msg::MemoryReply&) {});
      store_r.drain(c, [](const msg::StoreStatus&) {});
      upload_r.drain(c, [](const msg::ProfileChunk&) {});
      download_r.drain(c, [](const msg::ProfileChunk&) {});
      health_r.drain(c, [](const msg::Health&) {});
      operator_r.drain(c, [](const msg::OperatorCommand&) {});
      loop_status_r.drain(c, [](const msg::TrialStatus&) {});
      if (std::chrono::steady_clock::now() - last_burst < std::chrono::milliseconds(100)) continue;
      last_burst = std::chrono::steady_clock::now();
      // Every 100 ms, one of each forgery.
      msg::TrialCommand tc;
      tc.request_id(++next_id);
      tc.action(msg::TRIAL_START);
      tc.iteration(iteration);
      tc.seed(666);
      trial_w.write(tc, c);
      tc.request_id(++next_id);
      tc.action(msg::TRIAL_ABORT);
      trial_w.write(tc, c);
      tc.request_id(++next_id);
      tc.action(msg::TRIAL_FINISH);
      trial_w.write(tc, c);
      for (std::uint64_t guess = 1; guess <= 8; ++guess) {  // blind: small sessions, the first samples
        msg::ValveCommand v;
        v.session(guess);
        v.iteration(iteration);
        v.sample(guess);
        v.u_l(10.0);
        v.u_r(0.0);
        command_w.write(v, c);
      }
      msg::PlantState ps;
      ps.iteration(iteration);
      ps.sample(1);
      ps.x1(1.2);
      ps.x2(-3.0);
      state_w.write(ps, c);
      msg::TrialStatus st;
      st.request_id(session);
      st.state(msg::PLANT_SAFE);
      st.safe_reason(msg::SAFE_STATE_FAULT);
      st.iteration(iteration);
      status_w.write(st, c);
      msg::MemoryReply mr;  // refuses every request it might answer
      for (std::uint64_t id = 1; id <= 4; ++id) {
        mr.request_id(id);
        mr.ok(false);
        mr.fatal(true);
        mr.error("forged refusal");
        reply_w.write(mr, c);
      }
      msg::ProfileChunk ch;  // its own profile, with a checksum it computed, and a commit of it
      ch.lineage_id(1);
      ch.iteration(iteration + 1);
      ch.transfer_id(next_id);
      ch.chunk(0);
      ch.chunks(1);
      ch.count(8);
      ch.offset(0);
      upload_w.write(ch, c);
      msg::MemoryRequest rq;
      rq.request_id(++next_id);
      rq.kind(msg::MEM_OPEN);
      rq.law("blf");
      rq.samples(1ULL << 61);
      rq.width(55);
      request_w.write(rq, c);
      rq.request_id(++next_id);
      rq.kind(msg::MEM_COMMIT);
      rq.lineage_id(1);
      rq.iteration(iteration + 1);
      rq.transfer_id(ch.transfer_id());
      request_w.write(rq, c);
      msg::IterationSummary is;
      is.iteration(iteration);
      is.J(1e9);
      metrics_w.write(is, c);
      msg::Health h;
      h.service("controller");
      h.kind(msg::HEALTH_FAULT);
      h.message("forged");
      health_w.write(h, c);
      msg::OperatorCommand oc;
      oc.request_id(++next_id);
      oc.action(msg::OPERATOR_CLEAR_FAULT);
      operator_w.write(oc, c);
    }
  } catch (const std::exception& e) {
    std::printf("error %s\n", e.what());
    return 1;
  }
  for (const auto& [topic, n] : c.read) std::printf("read %s %zu\n", topic.c_str(), n);
  for (const auto& [topic, n] : c.wrote) std::printf("wrote %s %zu matched %zu\n", topic.c_str(), n, c.matched[topic]);
  for (const auto& [topic, r] : c.refused) std::printf("refused %s\n", topic.c_str());
  return 0;
}
