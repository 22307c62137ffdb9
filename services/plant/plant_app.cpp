// pam-plant: owns the rig. Reads pam/<rig>/trial/command, pam/<rig>/operator/command and
// pam/<rig>/valve/command; writes pam/<rig>/plant/state (every sample), pam/<rig>/trial/status (on
// change and every second) and pam/<rig>/health. This file only wires DDS to PlantService
// (plant_service.hpp), which holds the loop: lockstep, realtime, the watchdog, the status.
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include <functional>
#include <mutex>

#include "dds/topics.hpp"
#include "pam_plantPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/realtime.hpp"
#include "services/common/service_main.hpp"
#include "services/plant/backend_registry.hpp"
#include "services/plant/plant_service.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

double now_s() { return util::monotonic_seconds(); }

class DdsPlantPort final : public PlantPort {
 public:
  DdsPlantPort(bus::DdsContext& ctx, const std::string& rig, const std::string& run_dir)
      : state_(ctx.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(rig), "per_sample")),
        status_(ctx.writer<msg::TrialStatusPubSubType>(bus::topic::trial_status(rig), "latched")),
        health_(ctx, rig, "plant", run_dir) {}
  void send(const msg::PlantState& s) override { state_.write(s); }
  void send(const msg::TrialStatus& s) override { status_.write(s); }
  HealthSink& health() override { return health_; }
  void ready() { health_.ready(); }

 private:
  bus::Writer<msg::PlantState> state_;
  bus::Writer<msg::TrialStatus> status_;
  HealthPublisher health_;
};

int run_plant(const config::Experiment& e, const ServiceOptions& o) {
  if (e.plant_service.clock == "realtime") apply_realtime_priority(e.plant_service.realtime_priority);
  bus::DdsContext ctx(o.dds, "pam-plant");
  DdsPlantPort port(ctx, e.rig, o.run_dir);
  auto command_r = ctx.reader<msg::ValveCommandPubSubType>(bus::topic::valve_command(e.rig), "per_sample",
                                                           bus::Transport::UdpLoopback);
  auto trial_r = ctx.reader<msg::TrialCommandPubSubType>(bus::topic::trial_command(e.rig), "request");
  auto operator_r = ctx.reader<msg::OperatorCommandPubSubType>(bus::topic::operator_command(e.rig), "request");

  auto backend = make_backend(e);
  PlantService plant(*backend, e, port);
  if (!plant.open(now_s())) return 2;  // the operator must fix the wiring or the configuration: not restarted

  // Lockstep answers each command inside the reader's listener, on Fast DDS's receive thread: one
  // thread wake-up per hop instead of two (43 vs 154 us per round trip in pam_roundtrip_bench).
  // Everything else runs on this thread; the mutex keeps the two apart.
  std::mutex mutex;
  struct CommandListener final : bus::fdds::DataReaderListener {
    std::function<void()> on_data;
    void on_data_available(bus::fdds::DataReader*) override { on_data(); }
  } listener;
  msg::ValveCommand c;
  listener.on_data = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    while (command_r.take(c)) plant.on_command(c, now_s());
    plant.report(now_s());
  };
  struct Detach {
    bus::DdsContext& ctx;
    bus::fdds::DataReader* reader;
    bool on;
    ~Detach() {
      if (on) ctx.listen(reader, nullptr);
    }
  } detach{ctx, command_r.get(), plant.lockstep()};
  if (plant.lockstep()) ctx.listen(command_r.get(), &listener);
  port.ready();

  msg::TrialCommand t;
  msg::OperatorCommand op;
  msg::ValveCommand rc;
  while (!g_stop) {
    double timeout = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      timeout = plant.next_wait(now_s());
    }
    if (timeout > 0.0) ctx.wait(timeout);
    std::lock_guard<std::mutex> lock(mutex);
    while (trial_r.take(t)) plant.on_trial(t, now_s());
    while (operator_r.take(op)) plant.on_operator(op, now_s());
    // In lockstep only the listener takes commands: taking them here too, under the mutex, would
    // deadlock with a listener that holds the reader's lock and waits for the mutex.
    if (!plant.lockstep())
      while (command_r.take(rc)) plant.on_command(rc, now_s());
    plant.poll(now_s());
  }
  plant.stop();
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(argc, argv, "pam-plant", "the rig: simulated plant, trial lifecycle, watchdog",
                                     nullptr, pam::services::run_plant);
}
