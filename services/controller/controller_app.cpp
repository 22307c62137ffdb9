// pam-controller: the control law and the orchestration of iterations.
// Reads pam/<rig>/plant/loop_state, pam/<rig>/trial/loop_status, pam/<rig>/memory/reply and
// pam/<rig>/memory/download; writes pam/<rig>/valve/command, pam/<rig>/trial/command,
// pam/<rig>/controller/telemetry (every sample), pam/<rig>/controller/telemetry_sample (the
// same, flat, while someone reads it), pam/<rig>/controller/metrics (every iteration),
// pam/<rig>/memory/request, pam/<rig>/memory/upload and pam/<rig>/health.
// The protocol is ControllerSession's (controller_session.hpp); this file only puts DDS behind
// its port. Exits 0 when the experiment is done, 3 when the law diverged.
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <chrono>
#include <thread>

#include "bus/reader_roster.hpp"
#include "bus/topics.hpp"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/common/wire.hpp"
#include "services/controller/controller_session.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

// The service's DDS options with the roster as the participant's listener (the names of the
// participants discovered, for telemetry_reader_of).
bus::DdsOptions with_listener(bus::DdsOptions o, bus::ReaderRoster* roster) {
  o.listener = roster;
  return o;
}

class DdsControllerPort final : public ControllerPort {
 public:
  DdsControllerPort(const config::Experiment& e, const ServiceOptions& o)
      : ctx_(with_listener(o.dds, &telemetry_roster_), "pam-controller"),
        // Real time: best effort; lockstep: the row's reliable per_sample (bus::loop_reader_profile).
        state_r_(ctx_.reader<msg::PlantStatePubSubType>(
            bus::topic::plant_loop_state(), e.rig,
            bus::loop_reader_profile(bus::topic::plant_loop_state(), e.plant_service.realtime()),
            bus::Transport::OwnPort)),
        status_r_(ctx_.reader<msg::TrialStatusPubSubType>(bus::topic::trial_loop_status(), e.rig)),
        reply_r_(ctx_.reader<msg::MemoryReplyPubSubType>(bus::topic::memory_reply(), e.rig)),
        download_r_(
            ctx_.reader<msg::ProfileChunkPubSubType>(bus::topic::memory_download(), e.rig, bus::Transport::OwnPort)),
        command_w_(ctx_.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(), e.rig)),
        trial_w_(ctx_.writer<msg::TrialCommandPubSubType>(bus::topic::trial_command(), e.rig)),
        telemetry_w_(ctx_.writer<msg::ControllerTelemetryPubSubType>(bus::topic::telemetry(), e.rig,
                                                                     bus::History::Profile, &telemetry_roster_)),
        flat_w_(ctx_.writer<msg::TelemetrySamplePubSubType>(bus::topic::telemetry_sample(), e.rig)),
        metrics_w_(ctx_.writer<msg::IterationSummaryPubSubType>(bus::topic::metrics(), e.rig)),
        request_w_(ctx_.writer<msg::MemoryRequestPubSubType>(bus::topic::memory_request(), e.rig)),
        upload_w_(ctx_.writer<msg::ProfileChunkPubSubType>(bus::topic::memory_upload(), e.rig)),
        health_(ctx_, e.rig, "controller", o.run_dir) {}
  ~DdsControllerPort() override { ctx_.listen(state_r_.get(), nullptr); }

  // The per-sample path runs inside the state reader's listener (Fast DDS's receive thread): one
  // thread wake-up per hop instead of two. The main thread never takes from state_r_ (that would
  // deadlock with a listener holding the reader).
  void attach(ControllerSession& session) {
    listener_.on_data = [this, &session] {
      while (state_r_.take(state_)) session.on_state(wire::from_wire(state_));
    };
    ctx_.listen(state_r_.get(), &listener_);
  }

  // The per-sample sends (command, telemetry, flat) come from on_state, under the session's lock:
  // each fills its kept message.
  void send(const TrialRequest& r) override { trial_w_.write(wire::to_wire(r)); }
  void send(const ValveCommandView& c) override {
    wire::to_wire(c, command_);
    command_w_.write(command_);
  }
  void send(const TelemetryBatch& b) override {
    wire::to_wire(b, batch_);
    telemetry_w_.write(batch_);
  }
  void send(const TelemetrySample& s) override {
    wire::to_flat(s, flat_);
    flat_w_.write(flat_);
  }
  void send(const math::IterationMetrics& m) override { metrics_w_.write(wire::to_wire(m)); }
  void send(const MemoryRequestView& r) override { request_w_.write(wire::to_wire(r)); }
  bool send(const Chunk& c) override {
    wire::to_wire(c, upload_);
    return upload_w_.write(upload_);
  }
  bool upload_acknowledged(double timeout) override { return upload_w_.wait_acknowledged(timeout); }
  bool take(PlantView& v) override {
    if (!status_r_.take(status_)) return false;
    v = wire::from_wire(status_);
    return true;
  }
  bool take(std::uint64_t& request_id, Reply& r) override {
    if (!reply_r_.take(reply_)) return false;
    request_id = reply_.request_id();
    r = wire::from_wire(reply_);
    return true;
  }
  bool take(Chunk& c) override {
    if (!download_r_.take(download_)) return false;
    c = wire::view(download_);
    return true;
  }
  void wait(double seconds) override { ctx_.wait(seconds); }
  void sleep(double seconds) override { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }
  double now() override { return util::monotonic_seconds(); }
  bool stop_requested() override { return g_stop; }
  std::size_t telemetry_readers() override { return telemetry_w_.matched(); }
  bool telemetry_reader_of(const std::string& participant) override {
    return telemetry_roster_.matched_reader_of(participant);
  }
  std::string telemetry_reader_names() override { return telemetry_roster_.describe(); }
  std::size_t telemetry_sample_readers() override { return flat_w_.matched(); }
  std::size_t upload_readers() override { return upload_w_.matched(); }
  HealthSink& health() override { return health_; }
  void ready() { health_.ready(); }

 private:
  bus::ReaderRoster telemetry_roster_;  // before ctx_: the participant's listener outlives it
  bus::DdsContext ctx_;
  WakeOnStop wake_on_stop_{ctx_};
  bus::Reader<msg::PlantState> state_r_;
  bus::Reader<msg::TrialStatus> status_r_;
  bus::Reader<msg::MemoryReply> reply_r_;
  bus::Reader<msg::ProfileChunk> download_r_;
  bus::Writer<msg::ValveCommand> command_w_;
  bus::Writer<msg::TrialCommand> trial_w_;
  bus::Writer<msg::ControllerTelemetry> telemetry_w_;
  bus::Writer<msg::TelemetrySample> flat_w_;
  bus::Writer<msg::IterationSummary> metrics_w_;
  bus::Writer<msg::MemoryRequest> request_w_;
  bus::Writer<msg::ProfileChunk> upload_w_;
  HealthPublisher health_;
  // Made once: fastddsgen 2.x's message constructors allocate (they register the TypeObjects).
  msg::PlantState state_;
  msg::ValveCommand command_;
  msg::ControllerTelemetry batch_;
  msg::TelemetrySample flat_;
  msg::TrialStatus status_;
  msg::MemoryReply reply_;
  msg::ProfileChunk upload_, download_;
  struct StateListener final : bus::fdds::DataReaderListener {
    std::function<void()> on_data;
    void on_data_available(bus::fdds::DataReader*) override { on_data(); }
  } listener_;
};

std::size_t g_wait_readers = 1;
std::vector<std::string> g_wait_for;

int run_controller(const config::Experiment& e, const ServiceOptions& o) {
  enter_realtime(e, "pam-controller", LoopRole::Controller);  // before any thread: Fast DDS's inherit it
  DdsControllerPort port(e, o);
  // Request ids unique across restarts: the start time in microseconds, then counting.
  const auto first_id = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  ControllerSession session(e, port, o.run_dir, first_id);
  session.wait_for_readers(g_wait_readers, g_wait_for);
  port.attach(session);
  port.ready();
  return session.run();
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(
      argc, argv, "pam-controller", "the learning control law and the iterations",
      [](CLI::App& app) {
        app.add_option("--wait-readers", pam::services::g_wait_readers,
                       "readers of controller/telemetry to wait for (at most 10 s) before the first iteration: "
                       "the monitor, and a recorder (pamctl up --record passes 2)")
            ->capture_default_str()
            ->check(CLI::Range(std::size_t{0}, std::size_t{16}));
        app.add_option("--wait-for", pam::services::g_wait_for,
                       "participants (by name, e.g. pam-monitor) whose reader of controller/telemetry must be "
                       "matched before the first iteration, within the same 10 s (pamctl up passes pam-monitor "
                       "when it starts the monitor): another reader matching first does not start the run")
            ->allow_extra_args(false);
      },
      pam::services::run_controller);
}
