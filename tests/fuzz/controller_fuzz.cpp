// pam-controller's protocol (services/controller/controller_session.hpp): ControllerSession::run()
// whole, against a fake bus whose every answer the fuzzer's bytes can bend. The fake plant is a
// PamPlant stepped by the commands it gets (lockstep, as in tests/services/controller's FakeRig),
// so on_state() gets real states; each state can be delivered as it is, with a field changed
// (not finite, out of range, flagged, another sample or iteration), dropped, delivered twice, or
// accompanied by a forged trial status. The fake pam-memory answers each request right, not at
// all, with an error or a fatal error, for another request id, twice, with a field changed, or
// with a download that has a chunk changed or missing; an upload may not be acknowledged. When
// the bytes run out, everything behaves: the session then runs to its end. Time is the fake
// clock's (a 60 s deadline costs nothing); a script that keeps the session waiting for ever ends
// by stop_requested().
//
// Experiments: every law of math::law_names(), 20 samples of 0.1 ms, 3 iterations.
// Properties (beside ASan/UBSan): run() returns one of its documented exit codes (0-4); the
// valve commands are finite (unless memory holds an odd profile); an iteration's summary goes out only after memory
// said its commit was stored; a run that ends with 0 without a stop has stored every iteration; telemetry batches hold
// at most TELEMETRY_ROWS rows of the iteration running.
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "fuzz/fuzz_support.hpp"
#include "math/law_factory.hpp"
#include "math/pam_plant.hpp"
#include "services/common/profile_assembly.hpp"
#include "services/common/wire.hpp"
#include "services/controller/controller_session.hpp"
#include "util/fnv1a.hpp"

namespace {

using namespace pam;

constexpr std::uint32_t kIterations = 3;

std::vector<config::Experiment>& experiments() {
  static std::vector<config::Experiment> e = [] {
    std::vector<config::Experiment> v;
    for (const auto& law : math::law_names())
      v.push_back(config::load_experiment("", {"trial.duration=0.002", "trial.period=0.0001", "law.name=" + law,
                                               "trial.iterations=" + std::to_string(kIterations)}));
    return v;
  }();
  return e;
}

class Rig final : public services::ControllerPort, public services::HealthSink {
 public:
  Rig(fuzz::Input& in, const config::Experiment& e) : in_(in), e_(e), plant_(e.plant) {}
  void attach(services::ControllerSession& s) { session_ = &s; }

  std::map<std::uint32_t, std::vector<double>> stored;  // the fake memory's lineage
  bool stopped = false;
  bool odd_profile = false;  // memory holds values far from what a law learns

  // --- ControllerPort: the plant
  // --- ControllerPort: the domain's types, through wire to the messages this fake works on
  void send(const services::TrialRequest& r) override { sent(services::wire::to_wire(r)); }
  void send(const services::ValveCommandView& c) override {
    msg::ValveCommand m;
    services::wire::to_wire(c, m);
    sent(m);
  }
  void send(const services::TelemetryBatch& b) override {
    PAM_FUZZ_CHECK(b.count <= services::kTelemetryRows);
    PAM_FUZZ_CHECK(b.iteration >= 1 && b.iteration <= kIterations);
    for (std::size_t i = 0; i < b.count; ++i) PAM_FUZZ_CHECK(b.rows[i].iteration == b.iteration);
  }
  void send(const services::TelemetrySample& s) override {
    PAM_FUZZ_CHECK(s.iteration >= 1 && s.iteration <= kIterations);
  }
  void send(const math::IterationMetrics& m) override {
    PAM_FUZZ_CHECK(stored.count(m.iteration) == 1);  // committed before it is reported
  }
  void send(const services::MemoryRequestView& r) override { sent(services::wire::to_wire(r)); }
  bool send(const services::Chunk& c) override {
    msg::ProfileChunk m;
    services::wire::to_wire(c, m);
    uploads_.push_back(m);
    return in_.pick(32) != 31;  // a full history now and then
  }
  bool take(services::PlantView& v) override {
    msg::TrialStatus m;
    if (!pop(statuses_, m)) return false;
    v = services::wire::from_wire(m);
    return true;
  }
  bool take(std::uint64_t& request_id, services::Reply& r) override {
    msg::MemoryReply m;
    if (!pop(replies_, m)) return false;
    request_id = m.request_id();
    r = services::wire::from_wire(m);
    return true;
  }
  bool take(services::Chunk& c) override {
    if (!pop(downloads_, taken_)) return false;
    c = services::wire::view(taken_);
    return true;
  }

  void sent(const msg::TrialCommand& m) {
    if (m.action() != msg::TRIAL_START || m.request_id() == running_) return;
    switch (in_.pick(8)) {
      case 5: return;                                                             // the plant does not hear it
      case 6: status(msg::PLANT_HOMING, msg::SAFE_NONE, m.request_id()); return;  // still homing
      default: break;
    }
    running_ = m.request_id();
    k_ = m.iteration();
    n_ = 0;
    plant_.reset(m.seed(), k_);
    status(msg::PLANT_RUNNING);
    pending_.push_back(state_for(k_, 0));
  }
  void sent(const msg::ValveCommand& m) {
    if (!odd_profile) PAM_FUZZ_CHECK(std::isfinite(m.u()) && std::isfinite(m.u_l()) && std::isfinite(m.u_r()));
    if (m.session() != running_ || m.iteration() != k_ || m.sample() != n_) return;
    plant_.step(m.u_l(), m.u_r(), e_.trial.period, n_);
    if (++n_ == e_.trial.samples()) {
      status(msg::PLANT_DONE);
      return;
    }
    pending_.push_back(state_for(k_, n_));
  }
  // pam-memory
  void sent(const msg::MemoryRequest& m) {
    msg::MemoryReply r = answer(m);
    switch (in_.pick(16)) {
      case 9: return;  // lost
      case 10:
        r.ok(false);
        r.error("memory: refused (a fuzz script)");
        break;
      case 11:
        r.ok(false);
        r.fatal(true);
        r.error("store: the disk is full (a fuzz script)");
        break;
      case 12: r.request_id(in_.near<std::uint64_t>(m.request_id() + 1)); break;
      case 13: replies_.push_back(r); break;  // twice
      case 14:
        switch (in_.pick(4)) {
          case 0: r.iteration(in_.near<std::uint32_t>(r.iteration())); break;
          case 1: r.transfer_id(in_.near<std::uint64_t>(r.transfer_id())); break;
          case 2: r.checksum(in_.integral<std::uint64_t>()); break;
          default: r.lineage_id(in_.near<std::uint64_t>(r.lineage_id())); break;
        }
        break;
      default: break;
    }
    if (m.kind() == msg::MEM_COMMIT && r.ok() && r.request_id() == m.request_id()) stored[m.iteration()] = last_upload_;
    replies_.push_back(r);
  }
  bool upload_acknowledged(double timeout) override {
    if (in_.pick(16) != 15) return true;
    clock_ += timeout;
    return false;
  }

  void wait(double seconds) override {
    while (!pending_.empty()) {
      msg::PlantState s = pending_.front();
      pending_.pop_front();
      switch (in_.pick(32)) {
        case 26: mutate(s); break;
        case 27: continue;                                                 // lost
        case 28: session_->on_state(services::wire::from_wire(s)); break;  // twice
        case 29: forged_status(); break;
        case 30: stray_chunk(); break;
        default: break;
      }
      session_->on_state(services::wire::from_wire(s));
    }
    if (in_.pick(64) == 63) forged_status();
    clock_ += seconds;
    ++waits_;
  }
  void sleep(double seconds) override { clock_ += seconds; }
  double now() override { return clock_; }
  bool stop_requested() override {
    if (clock_ > 2000.0 || waits_ > 40000) stopped = true;
    return stopped;
  }
  std::size_t telemetry_readers() override { return in_.pick(16) == 15 ? 0 : 1; }
  bool telemetry_reader_of(const std::string&) override { return in_.pick(16) != 15; }
  std::string telemetry_reader_names() override { return "?"; }
  std::size_t telemetry_sample_readers() override { return in_.pick(2); }
  std::size_t upload_readers() override { return 1; }
  HealthSink& health() override { return *this; }

  // --- HealthSink
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string&) override {}
  void fault(std::uint32_t, const std::string&) override {}

 private:
  msg::MemoryReply answer(const msg::MemoryRequest& m) {
    msg::MemoryReply r;
    r.request_id(m.request_id());
    r.lineage_id(7);
    const std::uint32_t latest = stored.empty() ? 0 : stored.rbegin()->first;
    const std::size_t size = session_->core().samples() * session_->core().width();
    if (m.kind() == msg::MEM_OPEN) {
      r.ok(true);
      r.iteration(latest);
    } else if (m.kind() == msg::MEM_LOAD_LATEST || m.kind() == msg::MEM_LOAD) {
      if (latest == 0) {
        r.error("memory: nothing committed");
        return r;
      }
      const std::vector<double>& p = stored.at(latest);
      r.ok(true);
      r.iteration(latest);
      r.transfer_id(++transfers_);
      r.checksum(util::profile_checksum(p.data(), p.size()));
      std::vector<msg::ProfileChunk> chunks(services::wire::chunk_count(p.size()));
      for (std::size_t i = 0; i < chunks.size(); ++i)
        services::wire::fill_chunk(chunks[i], 7, latest, r.transfer_id(), p, i);
      switch (in_.pick(8)) {
        case 5: chunks.erase(chunks.begin()); break;
        case 6: chunks[0].data()[0] += 1.0; break;
        case 7: mutate(chunks[0]); break;
        default: break;
      }
      for (auto& c : chunks) downloads_.push_back(c);
    } else if (m.kind() == msg::MEM_COMMIT) {
      services::ProfileAssembler a;
      a.expect(m.transfer_id(), size);
      for (const auto& c : uploads_) a.offer(services::wire::view(c));
      uploads_.clear();
      if (a.complete() && util::profile_checksum(a.data().data(), a.data().size()) == m.checksum()) {
        last_upload_ = a.data();
        r.ok(true);
        r.iteration(m.iteration());
        r.checksum(m.checksum());
      } else {
        r.error("memory: transfer incomplete");
      }
    } else {
      fuzz::fail("the controller sent a request of an unknown kind");
    }
    return r;
  }

  void mutate(msg::PlantState& s) {
    switch (in_.pick(7)) {
      case 0: s.x1(in_.real(1e3)); break;
      case 1: s.x2(in_.real(1e3)); break;
      case 2: s.flags(in_.integral<std::uint32_t>()); break;
      case 3: s.sample(in_.near<std::uint64_t>(s.sample())); break;
      case 4: s.iteration(in_.near<std::uint32_t>(s.iteration())); break;
      case 5: s.t(in_.real(1e3)); break;
      default: s.x1(std::nan("")); break;
    }
  }
  void mutate(msg::ProfileChunk& c) {
    switch (in_.pick(6)) {
      case 0: c.chunks(in_.integral<std::uint32_t>()); break;
      case 1: c.count(in_.integral<std::uint32_t>()); break;
      case 2: c.offset(in_.integral<std::uint64_t>()); break;
      case 3: c.chunk(in_.integral<std::uint32_t>()); break;
      case 4: c.iteration(in_.integral<std::uint32_t>()); break;
      default: c.lineage_id(in_.integral<std::uint64_t>()); break;
    }
  }
  void forged_status() {
    msg::TrialStatus s;
    s.request_id(in_.pick(2) ? running_ : in_.integral<std::uint64_t>());
    s.state(in_.pick(8) == 7 ? in_.integral<std::uint32_t>() : in_.in<std::uint32_t>(0, msg::PLANT_HOMING));
    s.iteration(in_.near<std::uint32_t>(k_));
    s.samples_done(in_.near<std::uint64_t>(n_));
    s.samples_total(e_.trial.samples());
    s.safe_reason(in_.pick(8) == 7 ? in_.integral<std::uint32_t>() : in_.in<std::uint32_t>(0, msg::SAFE_RIG_FAULT));
    statuses_.push_back(s);
  }
  void stray_chunk() {
    msg::ProfileChunk c;
    c.lineage_id(7);
    c.transfer_id(in_.near<std::uint64_t>(transfers_));
    c.iteration(in_.near<std::uint32_t>(1));
    c.chunks(in_.near<std::uint32_t>(1));
    c.count(in_.near<std::uint32_t>(1));
    c.data()[0] = in_.real();
    c.checksum(util::profile_checksum(c.data().data(), std::min<std::size_t>(c.count(), msg::CHUNK_DOUBLES)));
    downloads_.push_back(c);
  }
  void status(std::uint32_t state, std::uint32_t reason = msg::SAFE_NONE, std::uint64_t request = 0) {
    msg::TrialStatus s;
    s.request_id(request ? request : running_);
    s.state(state);
    s.iteration(k_);
    s.samples_done(n_);
    s.samples_total(e_.trial.samples());
    s.safe_reason(reason);
    statuses_.push_back(s);
  }
  msg::PlantState state_for(std::uint32_t k, std::uint64_t n) const {
    msg::PlantState s;
    s.iteration(k);
    s.sample(n);
    s.t(static_cast<double>(n) * e_.trial.period);
    s.x1(plant_.state().x1);
    s.x2(plant_.state().x2);
    return s;
  }
  template <class T>
  static bool pop(std::deque<T>& q, T& out) {
    if (q.empty()) return false;
    out = q.front();
    q.pop_front();
    return true;
  }

  fuzz::Input& in_;
  const config::Experiment& e_;
  math::PamPlant plant_;
  services::ControllerSession* session_ = nullptr;
  std::uint64_t running_ = 0, n_ = 0, transfers_ = 1000;
  std::uint32_t k_ = 0;
  std::deque<msg::PlantState> pending_;
  std::deque<msg::TrialStatus> statuses_;
  std::deque<msg::MemoryReply> replies_;
  std::deque<msg::ProfileChunk> downloads_;
  std::vector<msg::ProfileChunk> uploads_;
  msg::ProfileChunk taken_;  // the download chunk a view was given of
  std::vector<double> last_upload_;
  double clock_ = 0.0;
  std::uint64_t waits_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  (void)experiments();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const config::Experiment& e = experiments()[in.in<std::size_t>(0, experiments().size() - 1)];
  const std::string run_dir = fuzz::scratch_dir() + "/controller";
  std::error_code ec;
  std::filesystem::remove_all(run_dir, ec);
  std::filesystem::create_directories(run_dir);
  Rig rig(in, e);
  // A restarted controller: memory already holds some iterations (the fake's own profiles).
  if (in.pick(4) == 3) {
    const std::size_t width = static_cast<std::size_t>(math::make_law(e.law)->profile_width());
    const std::uint32_t held = in.in<std::uint32_t>(1, kIterations);
    for (std::uint32_t k = 1; k <= held; ++k) {
      // What the store holds is finite (it refuses the rest); huge values are possible (a law that
      // ran away), and then a command that is not finite is too: the plant drops it.
      double v = 0.01 * k;
      if (in.pick(8) == 7) {
        v = in.real();
        if (!std::isfinite(v)) v = 1e300;
        rig.odd_profile = true;
      }
      rig.stored[k] = std::vector<double>(e.trial.samples() * width, v);
    }
  }
  services::ControllerSession session(e, rig, run_dir, 1000);
  rig.attach(session);
  const int rc = session.run();
  PAM_FUZZ_CHECK(rc >= 0 && rc <= services::ControllerSession::kStoreFull);
  if (rc == 0 && !rig.stopped)
    for (std::uint32_t k = 1; k <= kIterations; ++k) PAM_FUZZ_CHECK(rig.stored.count(k) == 1);
  return 0;
}
