// What plant_service_test.cpp drives PlantService with: a recording port, a rig without physics,
// the messages of the trial, valve and operator topics, and a capture of the log.
#pragma once

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "services/common/wire.hpp"
#include "services/plant/plant_service.hpp"
#include "services/plant/sim_backend.hpp"

namespace pam::services::plant_test {

constexpr double kPeriod = 1e-4;

// 1 ms at 0.1 ms: 10 samples.
inline config::Experiment ten_samples(std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"trial.duration=0.001", "trial.period=0.0001"};
  o.insert(o.end(), extra.begin(), extra.end());
  return config::load_experiment("", o);
}

struct RecordingHealth final : HealthSink {
  std::vector<std::string> events, faults;
  int ticks = 0;
  void tick(std::uint32_t) override { ++ticks; }
  void event(std::uint32_t, const std::string& text) override { events.push_back(text); }
  void fault(std::uint32_t, const std::string& text) override { faults.push_back(text); }
};

struct RecordingPort final : PlantPort {
  std::vector<msg::PlantState> states;
  std::vector<msg::TrialStatus> statuses;
  RecordingHealth record;
  // The port speaks the domain; the record keeps the wire's messages (through services/common/wire,
  // as pam-plant's app does), so the checks read what a peer reads.
  void send(const PlantSample& s) override {
    states.emplace_back();
    wire::to_wire(s, states.back());
  }
  void send(const PlantView& v) override {
    statuses.push_back(wire::to_wire(v));
    if (on_status) on_status(statuses.back());
  }
  HealthSink& health() override { return record; }
  const msg::TrialStatus& status() const { return statuses.back(); }
  // Called with every status as it goes out (a test looks at what is on disk then).
  std::function<void(const msg::TrialStatus&)> on_status;
};

// A rig without physics: x1 moves with u_l - u_r, homing takes `homing_ticks` ticks, a rig fault
// appears after the `fault_after`-th period, opening can fail.
struct FakeBackend final : PlantBackend {
  std::string open_error;
  int homing_ticks = 0;
  std::size_t fault_after = 0;  // 0 = never
  std::string fault;
  math::PlantState x;
  std::size_t periods = 0;
  int idles = 0, safe_outputs = 0, clears = 0;
  int homing_left = 0;
  int resets = 0;
  bool throw_in_home = false;  // an exception on the tick thread (plant_safety_test.cpp)
  bool real = false;           // real_rig(): its faults and "armed" are kept durably
  const char* name() const noexcept override { return "fake"; }
  bool real_rig() const noexcept override { return real; }
  void open(double) override {
    if (!open_error.empty()) throw std::runtime_error(open_error);
  }
  void reset(std::uint64_t, std::uint32_t) override {
    x = {0.1, 0.0};
    homing_left = homing_ticks;
    ++resets;
  }
  HomeResult home(double) override {
    if (throw_in_home) throw std::runtime_error("a test hook threw on the tick thread");
    return homing_left-- > 0 ? HomeResult::Moving : HomeResult::Ready;
  }
  void idle(double) noexcept override { ++idles; }
  const std::string* rig_fault() const noexcept override { return fault.empty() ? nullptr : &fault; }
  void clear_fault(double) override {
    fault.clear();
    ++clears;
  }
  math::PlantState state() const noexcept override { return x; }
  void apply(double u_l, double u_r, double, std::uint64_t) noexcept override {
    x.x1 += 1e-3 * (u_l - u_r);
    if (++periods == fault_after) fault = "sensor stuck";
  }
  bool safe_output() noexcept override {
    ++safe_outputs;
    return true;
  }
  bool state_ok() const noexcept override { return true; }
};

inline msg::TrialCommand trial(std::uint64_t request, std::uint32_t action, std::uint32_t iteration = 1,
                               std::uint64_t seed = 7) {
  msg::TrialCommand t;
  t.request_id(request);
  t.action(action);
  t.iteration(iteration);
  t.seed(seed);
  return t;
}

inline msg::ValveCommand command(std::uint64_t session, std::uint32_t iteration, std::uint64_t sample, double u_l = 2.5,
                                 double u_r = 2.5) {
  msg::ValveCommand c;
  c.session(session);
  c.iteration(iteration);
  c.sample(sample);
  c.u_l(u_l);
  c.u_r(u_r);
  return c;
}

inline msg::OperatorCommand clear_fault(std::uint64_t request) {
  msg::OperatorCommand op;
  op.request_id(request);
  op.action(msg::OPERATOR_CLEAR_FAULT);
  return op;
}

// The plant service over the simulation.
struct SimRig {
  explicit SimRig(const config::Experiment& experiment) : e(experiment), backend(e.plant), service(backend, e, port) {}
  config::Experiment e;
  SimBackend backend;
  RecordingPort port;
  PlantService service;
};

struct FakeRig {
  explicit FakeRig(const config::Experiment& experiment, SafetyStore* store = nullptr)
      : e(experiment), service(backend, e, port, store) {}
  config::Experiment e;
  FakeBackend backend;
  RecordingPort port;
  PlantService service;
};

// Captures what the service logs (spdlog's default logger) while it lives.
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    sink->set_pattern("%l: %v");
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace pam::services::plant_test
