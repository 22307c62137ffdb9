// pam_inject: a test tool that joins a live run on loopback and sends bad input for a bounded
// time: valve commands for a wrong iteration, from a stale controller (wrong session), for a
// future sample and with a NaN voltage, plant states with a NaN angle, and profile chunks with a
// wrong checksum. Exits 1 if the plant did not
// count the dropped commands.
//   pam_inject --rig RIG [--seconds 2]
// With DDS Security on (PAM_SECURITY unset or on) it is a buggy or stale process that holds the
// keys: its commands and chunks come with the controller's identity, its NaN states with the
// plant's (a second participant), since nothing without an identity reaches the services.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_trialPubSubTypes.h"

using namespace pam;

int main(int argc, char** argv) {
  CLI::App app{"pam_inject: bad input onto a live run (tests only)"};
  std::string rig;
  double seconds = 2.0;
  app.add_option("--rig", rig, "rig name")->required();
  app.add_option("--seconds", seconds, "how long")->check(CLI::Range(0.1, 120.0));
  bool stuck = false;
  app.add_flag("--stuck-reader", stuck,
               "instead: a reliable KEEP_ALL reader of memory/upload and memory/download (8 samples) that never "
               "reads, as a stuck dashboard subscribing to every topic would be, for --seconds");
  CLI11_PARSE(app, argc, argv);
  bus::DdsOptions o;
  o.domain = bus::default_domain();
  o.security = bus::tool_security("controller");
  bus::DdsContext ctx(o, "pam_inject");
  if (stuck) {
    // A generic subscriber: the default partition, reliable, KEEP_ALL with room for 8 samples, never read.
    auto* sub = ctx.participant()->create_subscriber(bus::fdds::SUBSCRIBER_QOS_DEFAULT);
    bus::fdds::DataReaderQos q = bus::fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = bus::fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = bus::fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 8;
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = 8;
    for (const auto& name : {bus::topic::memory_upload(rig), bus::topic::memory_download(rig)})
      if (!sub->create_datareader(ctx.topic<msg::ProfileChunkPubSubType>(name), q)) {
        std::printf("cannot create the stuck reader of %s\n", name.c_str());
        return 1;
      }
    std::printf("a reader of memory/upload and memory/download that never reads, for %.0f s\n", seconds);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return 0;
  }
  auto state_r = ctx.reader<msg::PlantStatePubSubType>(bus::topic::plant_loop_state(), rig);
  auto status_r = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_loop_status(), rig);  // the controller's
  auto command_w = ctx.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(), rig);
  bus::DdsOptions plant_o = o;
  plant_o.security.identity = "plant";
  bus::DdsContext plant_ctx(plant_o, "pam_inject_plant");
  auto state_w = plant_ctx.writer<msg::PlantStatePubSubType>(bus::topic::plant_loop_state(), rig);
  auto upload_w = ctx.writer<msg::ProfileChunkPubSubType>(bus::topic::memory_upload(), rig);

  std::uint64_t dropped_before = 0, dropped_after = 0;
  bool have_before = false;
  std::uint64_t session = 0;  // the running iteration's, from the plant's status
  std::size_t commands = 0, states = 0, chunks = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last_chunk = start;
  msg::PlantState s;
  msg::TrialStatus st;
  const double nan = std::nan("");
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
    ctx.wait(0.01);
    while (status_r.take(st)) {
      session = st.request_id();
      if (!have_before) {
        dropped_before = st.dropped_commands();
        have_before = true;
      }
      dropped_after = st.dropped_commands();
    }
    while (state_r.take(s)) {
      if (!std::isfinite(s.x1())) continue;  // our own
      msg::ValveCommand c;
      c.iteration(s.iteration() + 1000);  // wrong iteration
      c.sample(s.sample());
      c.u_l(2.5);
      c.u_r(2.5);
      command_w.write(c);
      c.session(session + 1);  // a stale or second controller: right iteration and sample
      c.iteration(s.iteration());
      command_w.write(c);
      c.session(session);  // a future sample: the plant must not apply it now
      c.sample(s.sample() + 5);
      c.u_l(nan);  // (NaN too, so that it can never be applied even if it arrives just in time)
      command_w.write(c);
      c.sample(s.sample());  // NaN voltage for the current sample, right session
      command_w.write(c);
      commands += 4;
      msg::PlantState bad = s;  // NaN angle for the current sample
      bad.x1(nan);
      state_w.write(bad);
      ++states;
    }
    if (std::chrono::steady_clock::now() - last_chunk > std::chrono::milliseconds(300)) {
      msg::ProfileChunk c;
      c.lineage_id(1);
      c.iteration(999);
      c.transfer_id(0xbadbadULL + chunks);
      c.chunk(0);
      c.chunks(2);
      c.count(16);
      c.offset(0);
      c.checksum(12345);  // wrong
      upload_w.write(c);
      ++chunks;
      last_chunk = std::chrono::steady_clock::now();
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the plant's next status
  while (status_r.take(st)) dropped_after = st.dropped_commands();
  std::printf("sent %zu bad commands, %zu NaN states, %zu corrupt chunks; the plant counted %llu dropped commands\n",
              commands, states, chunks, static_cast<unsigned long long>(dropped_after - dropped_before));
  if (commands == 0) {
    std::printf("saw no plant state: nothing was injected\n");
    return 1;
  }
  return dropped_after > dropped_before ? 0 : 1;
}
