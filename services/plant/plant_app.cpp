// pam-plant: owns the rig. Reads pam/<rig>/trial/command, pam/<rig>/operator/command and
// pam/<rig>/valve/command; writes pam/<rig>/plant/loop_state and plant/state (every sample), trial/loop_status and
// trial/status (on change and every second) and pam/<rig>/health. This file only wires DDS to PlantService
// (plant_service.hpp), which holds the loop: lockstep, realtime, the watchdog, the status.
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <time.h>

#include <atomic>
#include <cerrno>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/common/wire.hpp"
#include "services/plant/backend_registry.hpp"
#include "services/plant/plant_service.hpp"
#include "services/plant/safety_record.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

double now_s() { return util::monotonic_seconds(); }

class DdsPlantPort final : public PlantPort {
 public:
  DdsPlantPort(bus::DdsContext& ctx, const std::string& rig, const std::string& run_dir)
      : state_(ctx.writer<msg::PlantStatePubSubType>(bus::topic::plant_loop_state(), rig)),
        view_(ctx.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), rig)),
        status_(ctx.writer<msg::TrialStatusPubSubType>(bus::topic::trial_status(), rig)),
        loop_status_(ctx.writer<msg::TrialStatusPubSubType>(bus::topic::trial_loop_status(), rig)),
        health_(ctx, rig, "plant", run_dir) {
    view_.get()->set_listener(&view_readers_, bus::fdds::StatusMask::publication_matched());
    view_readers_.count = static_cast<int>(view_.matched());
  }
  ~DdsPlantPort() override { view_.get()->set_listener(nullptr); }
  DdsPlantPort(const DdsPlantPort&) = delete;
  DdsPlantPort& operator=(const DdsPlantPort&) = delete;
  // plant/loop_state for the controller; plant/state, the same sample, only while a dashboard, a
  // recorder or pam-foxglove reads it (nothing to encrypt or send otherwise).
  void send(const PlantSample& s) override {
    wire::to_wire(s, state_msg_);
    state_.write(state_msg_);
    if (view_readers_.count.load(std::memory_order_relaxed) > 0) view_.write(state_msg_);
  }
  // trial/loop_status for the controller, trial/status the same for the monitor, the operator and
  // dashboards (whose keys must not make a status the controller takes).
  void send(const PlantView& s) override {
    const msg::TrialStatus m = wire::to_wire(s);
    loop_status_.write(m);
    status_.write(m);
  }
  HealthSink& health() override { return health_; }
  void ready() { health_.ready(); }

 private:
  struct Matched final : bus::fdds::DataWriterListener {
    std::atomic<int> count{0};
    void on_publication_matched(bus::fdds::DataWriter*, const bus::fdds::PublicationMatchedStatus& s) override {
      count.store(s.current_count, std::memory_order_relaxed);
    }
  };
  bus::Writer<msg::PlantState> state_;
  bus::Writer<msg::PlantState> view_;
  Matched view_readers_;
  bus::Writer<msg::TrialStatus> status_, loop_status_;
  // The state message, made once: fastddsgen 2.x's constructors register the file's TypeObjects
  // each time (strings allocated, a global mutex taken), which the tick thread must not do.
  msg::PlantState state_msg_;
  HealthPublisher health_;
};

int run_plant(const config::Experiment& e, const ServiceOptions& o) {
  enter_realtime(e, "pam-plant");  // before any thread: Fast DDS's inherit it
  bus::DdsContext ctx(o.dds, "pam-plant");
  WakeOnStop wake_on_stop(ctx);
  DdsPlantPort port(ctx, e.rig, o.run_dir);
  // Real time: best effort; lockstep: the row's reliable per_sample (bus::loop_reader_profile).
  auto command_r = ctx.reader<msg::ValveCommandPubSubType>(
      bus::topic::valve_command(), e.rig,
      bus::loop_reader_profile(bus::topic::valve_command(), e.plant_service.realtime()), bus::Transport::OwnPort);
  auto trial_r = ctx.reader<msg::TrialCommandPubSubType>(bus::topic::trial_command(), e.rig);
  auto operator_r = ctx.reader<msg::OperatorCommandPubSubType>(bus::topic::operator_command(), e.rig);

  auto backend = make_backend(e);
  // Real valves: latched faults and "armed" outlive this process (services/plant/safety_record.hpp).
  std::unique_ptr<SafetyFile> record;
  if (backend->real_rig()) record = std::make_unique<SafetyFile>(o.run_dir + "/plant.safety");
  PlantService plant(*backend, e, port, record.get());
  if (!plant.open(now_s())) return 2;  // the operator must fix the wiring or the configuration: not restarted

  // The valve commands are taken inside the reader's listener, on Fast DDS's receive thread: one
  // thread wake-up per hop instead of two (43 vs 154 us per round trip in pam_roundtrip_bench).
  // Lockstep answers each there; realtime holds it for the tick thread, which wakes at each
  // period's absolute time (clock_nanosleep) and ticks. The main thread does the rest (trial and
  // operator commands, status, health). One priority-inheritance mutex keeps them apart.
  PiMutex mutex;
  struct CommandListener final : bus::fdds::DataReaderListener {
    std::function<void()> on_data;
    void on_data_available(bus::fdds::DataReader*) override { on_data(); }
  } listener;
  msg::ValveCommand c;
  bool stopping = false;  // under the mutex: after it, a callback still in flight touches nothing
  listener.on_data = [&] {
    std::lock_guard<PiMutex> lock(mutex);
    if (stopping) return;
    while (command_r.take(c)) plant.on_command(wire::from_wire(c), now_s());
    plant.report(now_s());
  };
  struct Detach {
    bus::DdsContext& ctx;
    bus::fdds::DataReader* reader;
    ~Detach() { ctx.listen(reader, nullptr); }
  } detach{ctx, command_r.get()};
  ctx.listen(command_r.get(), &listener);

  std::atomic<bool> quit{false};
  std::thread ticker;
  if (!plant.lockstep()) {
    ticker = std::thread([&] {
      // At the process's priority, as every thread of it (services/common/realtime.hpp: one above
      // the receive threads, it spun for good on OpenSSL's lock held by one of them).
      while (!quit.load(std::memory_order_relaxed)) {
        double due = 0.0;
        {
          std::lock_guard<PiMutex> lock(mutex);
          due = plant.next_tick();
        }
        if (due < 0.0) {  // not ticking (idle, done, safe): look again in a millisecond
          util::sleep_until_monotonic(now_s() + 0.001, &g_stop);
          continue;
        }
        util::sleep_until_monotonic(due, &g_stop);
        std::lock_guard<PiMutex> lock(mutex);
        plant.tick_due(now_s());  // catches what the loop throws: safe output, latched, failed()
      }
    });
  }
  struct Join {
    std::atomic<bool>& quit;
    std::thread& t;
    ~Join() {
      quit = true;
      if (t.joinable()) t.join();
    }
  } join{quit, ticker};
  port.ready();

  msg::TrialCommand t;
  msg::OperatorCommand op;
  bool failed = false;
  while (!g_stop && !failed) {
    double timeout = 0.0;
    {
      std::lock_guard<PiMutex> lock(mutex);
      timeout = plant.lockstep() ? plant.next_wait(now_s()) : 0.02;  // realtime: the tick thread ticks
    }
    if (timeout > 0.0) ctx.wait(timeout);
    std::lock_guard<PiMutex> lock(mutex);
    // Only the listener takes valve commands: taking them here too, under the mutex, would
    // deadlock with a listener that holds the reader's lock and waits for the mutex.
    while (trial_r.take(t)) plant.on_trial(wire::from_wire(t), now_s());
    while (operator_r.take(op)) plant.on_operator(wire::from_wire(op), now_s());
    plant.poll(now_s());
    failed = plant.failed();
  }
  quit = true;
  if (ticker.joinable()) ticker.join();
  // No command may reach the valves after the safe output: the listener goes first (its receive
  // thread runs above this one and would otherwise slip a command in between).
  {
    std::lock_guard<PiMutex> lock(mutex);
    stopping = true;
  }
  ctx.listen(command_r.get(), nullptr);
  std::lock_guard<PiMutex> lock(mutex);
  plant.stop();
  return plant.failed() ? 1 : 0;  // 1: restarted by the supervisor, and still latched
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(argc, argv, "pam-plant", "the rig: simulated plant, trial lifecycle, watchdog",
                                     nullptr, pam::services::run_plant);
}
