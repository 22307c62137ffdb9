// pam-monitor's message handler (services/monitor/monitor_service.hpp): MonitorService's on_*
// methods with messages from the fuzzer's bytes, with the live page's feed attached (LiveFeed),
// the table to /dev/null and the run folder (summary.csv, sometimes traces) in a scratch folder.
// Telemetry comes as the controller sends it (batches of consecutive samples of a made-up
// trajectory, a whole iteration at times) with a field changed now and then: a sample skipped or
// repeated, another iteration, a value not finite, a count beyond the batch. Summaries, plant and
// store statuses and health messages carry any values and any text (names and messages longer
// than the IDL's bounds, control characters, bytes that are not UTF-8).
//
// Properties (beside ASan/UBSan): every JSON document the live page would send (update() of a
// browser's cursor, snapshot()) is valid JSON (a small strict parser: no NaN or Infinity, no raw
// control character in a string); the mismatch and gap counts never go down.
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "fuzz/fuzz_support.hpp"
#include "math/law_factory.hpp"
#include "services/common/wire.hpp"
#include "services/monitor/live_feed.hpp"
#include "services/monitor/monitor_service.hpp"

namespace {

using namespace pam;
using services::FeedCursor;
using services::LiveSettings;
using services::TelemetrySample;

constexpr std::uint32_t kIterations = 3;

const config::Experiment& experiment() {
  static const config::Experiment e = config::load_experiment(
      "", {"trial.duration=0.002", "trial.period=0.0001", "trial.iterations=" + std::to_string(kIterations)});
  return e;
}

// A strict JSON parser, enough to say whether a document is valid (RFC 8259).
class Json {
 public:
  static bool valid(const std::string& s) {
    Json j(s);
    j.ws();
    if (!j.value(0)) return false;
    j.ws();
    return j.i_ == s.size();
  }

 private:
  explicit Json(const std::string& s) : s_(s) {}
  bool value(int depth) {
    if (depth > 64 || i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') return string();
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) return number();
    for (const char* lit : {"true", "false", "null"})
      if (s_.compare(i_, std::strlen(lit), lit) == 0) return i_ += std::strlen(lit), true;
    return false;
  }
  bool object(int depth) {
    ++i_;
    ws();
    if (peek('}')) return ++i_, true;
    for (;;) {
      ws();
      if (!peek('"') || !string()) return false;
      ws();
      if (!peek(':')) return false;
      ++i_;
      ws();
      if (!value(depth + 1)) return false;
      ws();
      if (peek('}')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool array(int depth) {
    ++i_;
    ws();
    if (peek(']')) return ++i_, true;
    for (;;) {
      ws();
      if (!value(depth + 1)) return false;
      ws();
      if (peek(']')) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool string() {
    ++i_;
    while (i_ < s_.size()) {
      const unsigned char c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return true;
      if (c < 0x20) return false;
      if (c == '\\') {
        if (i_ >= s_.size()) return false;
        const char e = s_[i_++];
        if (e == 'u') {
          for (int k = 0; k < 4; ++k)
            if (i_ >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[i_++]))) return false;
        } else if (std::string("\"\\/bfnrt").find(e) == std::string::npos) {
          return false;
        }
      }
    }
    return false;
  }
  bool number() {
    const std::size_t start = i_;
    if (peek('-')) ++i_;
    if (peek('0')) {
      ++i_;
    } else if (!digits()) {
      return false;
    }
    if (peek('.')) {
      ++i_;
      if (!digits()) return false;
    }
    if (peek('e') || peek('E')) {
      ++i_;
      if (peek('+') || peek('-')) ++i_;
      if (!digits()) return false;
    }
    return i_ > start;
  }
  bool digits() {
    const std::size_t start = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    return i_ > start;
  }
  bool peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

void check_json(const std::string& doc) {
  if (!Json::valid(doc)) {
    std::fprintf(stderr, "invalid JSON from the live feed:\n%s\n", doc.c_str());
    fuzz::fail("the live page's JSON is valid");
  }
}

class Harness {
 public:
  Harness(fuzz::Input& in, const std::string& dir, std::FILE* table)
      : in_(in), e_(experiment()), feed_(settings()), service_(e_, dir, in.pick(4) == 3, 0.0, &feed_, table) {}

  void step() {
    switch (in_.pick(10)) {
      case 0:
      case 1: telemetry(); break;
      case 2: iteration(); break;
      case 3: summary(); break;
      case 4: status(); break;
      case 5: store(); break;
      case 6: health(); break;
      case 7: browse(); break;
      default:
        now_ += static_cast<double>(in_.in<int>(0, 5000)) / 1000.0;
        service_.check_silence(now_);
        break;
    }
    PAM_FUZZ_CHECK(service_.mismatches() >= mismatches_ && service_.core().gaps() >= gaps_);
    mismatches_ = service_.mismatches();
    gaps_ = service_.core().gaps();
  }
  void finish() {
    browse();
    check_json(feed_.snapshot(now_));
    service_.finish();
  }

 private:
  LiveSettings settings() {
    LiveSettings s;
    s.law = math::law_name(e_.law.kind);
    s.period = e_.trial.period;
    s.samples = e_.trial.samples();
    s.iterations = e_.trial.iterations;
    s.points = in_.pick(2) ? 8 : 500;
    s.max_summaries = 4;
    return s;
  }

  TelemetrySample sample(std::uint32_t k, std::uint64_t n) {
    TelemetrySample s;
    s.iteration = k;
    s.sample = n;
    const double t = static_cast<double>(n) * e_.trial.period;
    s.row = {t, 0.1 * t, 0.1, 0.1 * t + 0.01, 0.1, 0.01, 0.0, 0.02, 0.02, 0.1, 0.2, 0.3, 2.6, 2.4};
    s.rho = 0.5;
    s.varrho = 0.25;
    return s;
  }
  void mutate(TelemetrySample& s) {
    double* fields[] = {&s.row.t, &s.row.x1, &s.row.x2, &s.row.e1, &s.row.s_phi, &s.row.u, &s.row.u_l, &s.rho};
    switch (in_.pick(5)) {
      case 0: s.sample = in_.near<std::uint64_t>(s.sample); break;
      case 1: s.iteration = in_.near<std::uint32_t>(s.iteration); break;
      case 2:
        s.fault = true;
        s.clipped = in_.boolean();
        break;
      default: *fields[in_.pick(8)] = in_.real(1e6); break;
    }
  }
  // One batch of consecutive samples from where the last one stopped.
  void telemetry() {
    msg::ControllerTelemetry t;
    const std::uint32_t rows = in_.in<std::uint32_t>(1, msg::TELEMETRY_ROWS);
    t.iteration(k_);
    for (std::uint32_t i = 0; i < rows; ++i) {
      TelemetrySample s = sample(k_, next_++);
      if (in_.pick(16) == 15) mutate(s);
      services::wire::to_wire(s, t.rows()[i]);
    }
    t.count(in_.pick(16) == 15 ? in_.integral<std::uint32_t>() : rows);
    if (in_.pick(16) == 15) t.iteration(in_.near<std::uint32_t>(k_));
    services::wire::for_each_sample(t, [&](const TelemetrySample& s) { service_.on_telemetry(s); });
    if (next_ >= e_.trial.samples() && in_.pick(2)) new_iteration();
  }
  // A whole iteration, batch by batch, as a controller that keeps up sends it.
  void iteration() {
    new_iteration();
    while (next_ < e_.trial.samples()) {
      msg::ControllerTelemetry t;
      t.iteration(k_);
      std::uint32_t i = 0;
      for (; i < msg::TELEMETRY_ROWS && next_ < e_.trial.samples(); ++i)
        services::wire::to_wire(sample(k_, next_++), t.rows()[i]);
      t.count(i);
      services::wire::for_each_sample(t, [&](const TelemetrySample& s) { service_.on_telemetry(s); });
    }
  }
  void new_iteration() {
    k_ = in_.near<std::uint32_t>(k_ + 1);
    next_ = 0;
  }
  void summary() {
    msg::IterationSummary m;
    m.iteration(in_.near<std::uint32_t>(k_));
    m.J(in_.real(1.0));
    m.constraint_ok(in_.boolean());
    m.theorem_bound_ok(in_.boolean());
    m.max_abs_e1(in_.real(1.0));
    m.max_abs_e1_after_2s(in_.real(1.0));
    m.rms_e1(in_.real(1.0));
    m.max_abs_u(in_.real(1.0));
    m.rms_u(in_.real(1.0));
    m.valve_clipped_samples(in_.integral<std::uint64_t>());
    m.samples(in_.near<std::uint64_t>(e_.trial.samples()));
    service_.on_summary(services::wire::from_wire(m));
  }
  void status() {
    msg::TrialStatus s;
    s.request_id(in_.integral<std::uint64_t>());
    s.state(in_.near<std::uint32_t>(in_.in<std::uint32_t>(0, msg::PLANT_HOMING)));
    s.iteration(in_.near<std::uint32_t>(k_));
    s.samples_done(in_.near<std::uint64_t>(next_));
    s.samples_total(in_.near<std::uint64_t>(e_.trial.samples()));
    s.late_commands(in_.integral<std::uint64_t>());
    s.dropped_commands(in_.integral<std::uint64_t>());
    s.safe_events(in_.near<std::uint64_t>(safe_events_++));
    s.valve_clipped(in_.integral<std::uint64_t>());
    s.safe_reason(in_.near<std::uint32_t>(in_.in<std::uint32_t>(0, msg::SAFE_RIG_FAULT)));
    service_.on_status(services::wire::from_wire(s));
  }
  void store() {
    msg::StoreStatus s;
    s.database(in_.pick(2) ? std::string("runs/memory.sqlite") : in_.text(300));
    s.lineages(in_.integral<std::uint32_t>());
    s.lineage_id(in_.integral<std::uint64_t>());
    s.latest_iteration(in_.near<std::uint32_t>(k_));
    s.latest_checksum(in_.integral<std::uint64_t>());
    s.latest_bytes(in_.integral<std::uint64_t>());
    s.commits(in_.integral<std::uint64_t>());
    s.rejected_chunks(in_.integral<std::uint64_t>());
    s.quarantined(in_.integral<std::uint32_t>());
    service_.on_store(services::wire::from_wire(s));
  }
  void health() {
    static const char* const services[] = {"plant", "controller", "memory", "monitor"};
    msg::Health h;
    h.service(in_.pick(4) == 3 ? in_.text(40) : services[in_.pick(4)]);
    h.pid(in_.integral<std::uint32_t>());
    h.kind(in_.near<std::uint32_t>(in_.in<std::uint32_t>(msg::HEALTH_ALIVE, msg::HEALTH_FAULT)));
    h.iteration(in_.near<std::uint32_t>(k_));
    h.message(in_.text(300));
    now_ += static_cast<double>(in_.in<int>(0, 2000)) / 1000.0;
    service_.on_health(services::wire::from_wire(h), now_);
  }
  // A browser's next update, sometimes a new browser.
  void browse() {
    if (in_.pick(8) == 7) cursor_ = FeedCursor{};
    if (const auto doc = feed_.update(cursor_, now_)) check_json(*doc);
  }

  fuzz::Input& in_;
  const config::Experiment& e_;
  services::LiveFeed feed_;
  services::MonitorService service_;
  services::FeedCursor cursor_;
  double now_ = 100.0;
  std::uint32_t k_ = 1;
  std::uint64_t next_ = 0, safe_events_ = 0, mismatches_ = 0, gaps_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  (void)experiment();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::FILE* table = std::fopen("/dev/null", "w");
  fuzz::Input in(data, size);
  const std::string dir = fuzz::scratch_dir() + "/monitor";
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  {
    Harness h(in, dir, table);
    for (int i = 0; i < 64 && !in.empty(); ++i) h.step();
    h.finish();
  }
  return 0;
}
