// pam-plant's message handler (services/plant/plant_service.hpp): PlantService's on_trial,
// on_command, on_operator, poll, report and next_wait, driven by a script from the fuzzer's bytes
// over a recording PlantPort and the simulation backend (sim, or sim_lag) wrapped in
// CheckedBackend, which can also play a rig's homing and latched faults. The experiment is one of
// four (lockstep or realtime clock, sim or sim_lag), 20 samples of 0.1 ms, watchdog 5 ms.
//
// Properties (beside ASan/UBSan): the voltages reaching the valves are finite and in range, and
// none after the safe output; each state sent is of the current iteration, finite in time, at a
// sample within the iteration; each status has samples_done <= samples_total; next_wait() is
// finite and not negative; an iteration is Running only after a start request.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/plant_service_fuzz_backend.hpp"
#include "services/common/wire.hpp"
#include "services/plant/plant_service.hpp"
#include "services/plant/sim_backend.hpp"
#include "services/plant/sim_lag_backend.hpp"

namespace {

using namespace pam;

std::vector<config::Experiment>& experiments() {
  static std::vector<config::Experiment> e = [] {
    std::vector<config::Experiment> v;
    for (const char* clock : {"lockstep", "realtime"})
      for (const char* backend : {"sim", "sim_lag"})
        v.push_back(config::load_experiment("", {"trial.duration=0.002", "trial.period=0.0001", "plant.watchdog=0.005",
                                                 std::string("plant.clock=") + clock,
                                                 std::string("plant.backend=") + backend, "plant.valve_lag=0.002"}));
    return v;
  }();
  return e;
}

class Port final : public services::PlantPort, public services::HealthSink {
 public:
  std::vector<msg::PlantState> states;
  std::uint64_t statuses = 0;
  std::uint64_t total = 0;
  const services::PlantService* service = nullptr;

  // The port speaks the domain; the harness checks the wire's messages (through services/common/wire,
  // as pam-plant's app does).
  void send(const services::PlantSample& p) override {
    msg::PlantState s;
    services::wire::to_wire(p, s);
    PAM_FUZZ_CHECK(service != nullptr);
    PAM_FUZZ_CHECK(s.iteration() == service->core().iteration());
    PAM_FUZZ_CHECK(std::isfinite(s.t()) && s.t() >= 0);
    PAM_FUZZ_CHECK(s.sample() <= total);
    if (states.size() > 64) states.erase(states.begin());
    states.push_back(s);
  }
  void send(const services::PlantView& v) override {
    const msg::TrialStatus s = services::wire::to_wire(v);
    ++statuses;
    PAM_FUZZ_CHECK(s.samples_done() <= s.samples_total());
    PAM_FUZZ_CHECK(s.state() <= msg::PLANT_HOMING);
  }
  HealthSink& health() override { return *this; }
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string&) override {}
  void fault(std::uint32_t, const std::string&) override {}
};

class Harness {
 public:
  Harness(fuzz::Input& in, const config::Experiment& e)
      : in_(in),
        e_(e),
        backend_(e.plant_service.backend == "sim_lag"
                     ? std::unique_ptr<services::PlantBackend>(new services::SimLagBackend(e))
                     : std::unique_ptr<services::PlantBackend>(new services::SimBackend(e)),
                 e.plant.valves),
        service_(backend_, e_, port_) {
    port_.service = &service_;
    port_.total = e_.trial.samples();
    backend_.homing_calls = in_.pick(4) == 0 ? in_.in<int>(0, 5) : 0;
    backend_.homing_fails = in_.pick(16) == 0;
    backend_.fault_after = in_.pick(8) == 0 ? in_.in<std::uint64_t>(1, 40) : 0;
    backend_.on_arrival = in_.pick(8) == 0;
    PAM_FUZZ_CHECK(service_.open(now_));
  }

  void step() {
    switch (in_.pick(10)) {
      case 0: trial(); break;
      case 1:
      case 2: answer(); break;
      case 3: run(); break;
      case 4: command(); break;
      case 5: {
        msg::OperatorCommand op;
        op.request_id(in_.near<std::uint64_t>(++operator_id_));
        op.action(in_.near<std::uint32_t>(msg::OPERATOR_CLEAR_FAULT));
        guarded([&] { service_.on_operator(services::wire::from_wire(op), now_); });
        break;
      }
      case 6: backend_.bad_start = in_.boolean(); break;
      case 7: guarded([&] { service_.report(now_); }); break;
      default: poll(); break;
    }
    const double w = service_.next_wait(now_);
    PAM_FUZZ_CHECK(std::isfinite(w) && w >= 0);
    if (service_.core().mode() == services::PlantMode::Running) PAM_FUZZ_CHECK(started_);
  }
  void poll() {
    now_ += static_cast<double>(in_.in<int>(0, 1000)) * 1e-5;  // up to 10 ms
    guarded([&] { service_.poll(now_); });
  }
  void finish() { service_.stop(); }

 private:
  // Runs `f`; outside Running (and not a start), the valves must not move.
  template <class F>
  void guarded(F f) {
    const services::PlantMode before = service_.core().mode();
    const std::uint64_t applies = backend_.applies;
    f();
    if (before != services::PlantMode::Running && before != services::PlantMode::Homing)
      PAM_FUZZ_CHECK(backend_.applies == applies);
  }

  void trial() {
    msg::TrialCommand t;
    t.request_id(in_.pick(4) == 0 ? request_ : in_.near<std::uint64_t>(request_ + 1));
    t.action(in_.pick(8) == 0 ? in_.integral<std::uint32_t>()
                              : in_.in<std::uint32_t>(msg::TRIAL_START, msg::TRIAL_FINISH));
    t.iteration(in_.near<std::uint32_t>(iteration_ + 1));
    t.seed(in_.pick(2) ? 7 : in_.integral<std::uint64_t>());
    if (t.action() == msg::TRIAL_START && t.request_id() != request_) {
      started_ = true;
      iteration_ = t.iteration();
      session_ = t.request_id();
    }
    request_ = t.request_id();
    service_.on_trial(services::wire::from_wire(t),
                      now_);  // a start applies nothing, but homing may (CheckedBackend checks the rest)
  }

  // The command that answers the latest state, as a controller would (with one field off at times).
  msg::ValveCommand answer_to_latest() {
    msg::ValveCommand c;
    const msg::PlantState* s = port_.states.empty() ? nullptr : &port_.states.back();
    c.session(in_.near<std::uint64_t>(session_));
    c.iteration(in_.near<std::uint32_t>(s ? s->iteration() : iteration_));
    c.sample(in_.near<std::uint64_t>(s ? s->sample() : 0));
    c.u_l(in_.real_near(2.5 + 0.1 * static_cast<double>(c.sample() % 7), 20));
    c.u_r(in_.real_near(2.5, 20));
    c.u(c.u_l() - c.u_r());
    return c;
  }
  void answer() {
    const msg::ValveCommand c = answer_to_latest();
    guarded([&] { service_.on_command(services::wire::from_wire(c), now_); });
  }
  // Answers the next n states at once, with a little time between (a controller that keeps up).
  void run() {
    for (int n = in_.in<int>(1, 30); n > 0; --n) {
      msg::ValveCommand c;
      const msg::PlantState* s = port_.states.empty() ? nullptr : &port_.states.back();
      c.session(session_);
      c.iteration(s ? s->iteration() : iteration_);
      c.sample(s ? s->sample() : 0);
      c.u_l(2.5 + 0.05 * static_cast<double>(n));
      c.u_r(2.5);
      guarded([&] { service_.on_command(services::wire::from_wire(c), now_); });
      now_ += e_.trial.period;
      guarded([&] { service_.poll(now_); });
    }
  }
  void command() {
    msg::ValveCommand c;
    c.session(in_.integral<std::uint64_t>());
    c.iteration(in_.integral<std::uint32_t>());
    c.sample(in_.integral<std::uint64_t>());
    c.u(in_.real(1e3));
    c.u_l(in_.real(1e3));
    c.u_r(in_.real(1e3));
    guarded([&] { service_.on_command(services::wire::from_wire(c), now_); });
  }

  fuzz::Input& in_;
  const config::Experiment& e_;
  fuzz::CheckedBackend backend_;
  Port port_;
  services::PlantService service_;
  double now_ = 1000.0;
  std::uint64_t request_ = 0, session_ = 0, operator_id_ = 0;
  std::uint32_t iteration_ = 0;
  bool started_ = false;
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  (void)experiments();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const config::Experiment& e = experiments()[in.pick(4)];
  Harness h(in, e);
  for (int i = 0; i < 96 && !in.empty(); ++i) h.step();
  h.poll();
  h.finish();
  return 0;
}
