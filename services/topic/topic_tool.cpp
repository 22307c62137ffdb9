#include "services/topic/topic_tool.hpp"

#include "bus/topic_table.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace pam::services::topic {

const std::vector<TopicInfo>& catalog() {
  static const std::vector<TopicInfo> c = [] {
    std::vector<TopicInfo> out;
    for (const auto& r : bus::topic_table()) out.push_back({r.what, r.type, r.profile, r.dashboard, r.recorded});
    return out;
  }();
  return c;
}

std::optional<std::pair<TopicInfo, std::string>> resolve(const std::string& name, const std::string& rig) {
  std::string what = name;
  std::string r = rig;
  if (name.rfind("pam/", 0) == 0) {  // pam/<rig>/<what>
    const auto slash = name.find('/', 4);
    if (slash == std::string::npos) return std::nullopt;
    r = name.substr(4, slash - 4);
    what = name.substr(slash + 1);
  }
  for (const auto& t : catalog())
    if (t.what == what) return std::make_pair(t, "pam/" + r + "/" + what);
  return std::nullopt;
}

namespace {

// A tiny JSON object builder.
class Obj {
 public:
  Obj& num(const char* k, double v) {
    key(k);
    if (!std::isfinite(v)) {
      out_ << "null";
    } else {
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", v);
      out_ << b;
    }
    return *this;
  }
  Obj& uint(const char* k, unsigned long long v) {
    key(k);
    out_ << v;
    return *this;
  }
  Obj& boolean(const char* k, bool v) {
    key(k);
    out_ << (v ? "true" : "false");
    return *this;
  }
  Obj& str(const char* k, const std::string& v) {
    key(k);
    out_ << '"';
    for (const char c : v) {
      if (c == '"' || c == '\\')
        out_ << '\\' << c;
      else if (static_cast<unsigned char>(c) < 0x20) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", c);
        out_ << b;
      } else
        out_ << c;
    }
    out_ << '"';
    return *this;
  }
  Obj& raw(const char* k, const std::string& json) {
    key(k);
    out_ << json;
    return *this;
  }
  std::string done() { return out_.str() + "}"; }

 private:
  void key(const char* k) {
    out_ << (first_ ? "{" : ",") << '"' << k << "\":";
    first_ = false;
  }
  std::ostringstream out_;
  bool first_ = true;
};

std::string row_json(const msg::TelemetryRow& r) {
  return Obj()
      .uint("sample", r.sample())
      .num("t", r.t())
      .num("x1", r.x1())
      .num("x2", r.x2())
      .num("x1d", r.x1d())
      .num("x2d", r.x2d())
      .num("e1", r.e1())
      .num("e2", r.e2())
      .num("s", r.s())
      .num("s_phi", r.s_phi())
      .num("u1", r.u1())
      .num("u2", r.u2())
      .num("u", r.u())
      .num("u_l", r.u_l())
      .num("u_r", r.u_r())
      .num("rho", r.rho())
      .num("varrho", r.varrho())
      .boolean("fault", r.fault())
      .boolean("clipped", r.clipped())
      .done();
}

}  // namespace

std::string to_json(const msg::PlantState& s) {
  return Obj()
      .uint("iteration", s.iteration())
      .uint("sample", s.sample())
      .num("t", s.t())
      .num("x1", s.x1())
      .num("x2", s.x2())
      .uint("flags", s.flags())
      .done();
}
std::string to_json(const msg::ValveCommand& s) {
  return Obj()
      .uint("session", s.session())
      .uint("iteration", s.iteration())
      .uint("sample", s.sample())
      .num("u", s.u())
      .num("u_l", s.u_l())
      .num("u_r", s.u_r())
      .done();
}
std::string to_json(const msg::TrialCommand& s) {
  return Obj()
      .uint("request_id", s.request_id())
      .uint("action", s.action())
      .uint("iteration", s.iteration())
      .uint("seed", s.seed())
      .done();
}
std::string to_json(const msg::TrialStatus& s) {
  return Obj()
      .uint("request_id", s.request_id())
      .uint("state", s.state())
      .uint("iteration", s.iteration())
      .uint("samples_done", s.samples_done())
      .uint("samples_total", s.samples_total())
      .uint("late_commands", s.late_commands())
      .uint("dropped_commands", s.dropped_commands())
      .uint("safe_events", s.safe_events())
      .uint("valve_clipped", s.valve_clipped())
      .uint("safe_reason", s.safe_reason())
      .done();
}
std::string to_json(const msg::OperatorCommand& s) {
  return Obj().uint("request_id", s.request_id()).uint("action", s.action()).done();
}
std::string to_json(const msg::ControllerTelemetry& s) {
  std::string rows = "[";
  for (std::uint32_t i = 0; i < s.count() && i < msg::TELEMETRY_ROWS; ++i)
    rows += (i ? "," : "") + row_json(s.rows()[i]);
  rows += "]";
  return Obj().uint("iteration", s.iteration()).uint("count", s.count()).raw("rows", rows).done();
}
std::string to_json(const msg::TelemetrySample& s) {
  return Obj()
      .uint("iteration", s.iteration())
      .uint("sample", s.sample())
      .num("t", s.t())
      .num("x1", s.x1())
      .num("x2", s.x2())
      .num("x1d", s.x1d())
      .num("x2d", s.x2d())
      .num("e1", s.e1())
      .num("e2", s.e2())
      .num("s", s.s())
      .num("s_phi", s.s_phi())
      .num("u1", s.u1())
      .num("u2", s.u2())
      .num("u", s.u())
      .num("u_l", s.u_l())
      .num("u_r", s.u_r())
      .num("rho", s.rho())
      .num("varrho", s.varrho())
      .boolean("fault", s.fault())
      .boolean("clipped", s.clipped())
      .done();
}
std::string to_json(const msg::IterationSummary& s) {
  return Obj()
      .uint("iteration", s.iteration())
      .num("J", s.J())
      .boolean("constraint_ok", s.constraint_ok())
      .boolean("theorem_bound_ok", s.theorem_bound_ok())
      .num("max_abs_e1", s.max_abs_e1())
      .num("max_abs_e1_after_2s", s.max_abs_e1_after_2s())
      .num("rms_e1", s.rms_e1())
      .num("max_abs_u", s.max_abs_u())
      .num("rms_u", s.rms_u())
      .uint("valve_clipped_samples", s.valve_clipped_samples())
      .uint("samples", s.samples())
      .done();
}
std::string to_json(const msg::StoreStatus& s) {
  return Obj()
      .str("database", s.database().to_string())
      .uint("lineages", s.lineages())
      .uint("lineage_id", s.lineage_id())
      .uint("latest_iteration", s.latest_iteration())
      .uint("latest_checksum", s.latest_checksum())
      .uint("latest_bytes", s.latest_bytes())
      .uint("commits", s.commits())
      .uint("rejected_chunks", s.rejected_chunks())
      .uint("quarantined", s.quarantined())
      .done();
}
std::string to_json(const msg::Health& s) {
  return Obj()
      .str("service", s.service().to_string())
      .uint("pid", s.pid())
      .uint("kind", s.kind())
      .uint("iteration", s.iteration())
      .str("message", s.message().to_string())
      .done();
}
std::string to_json(const msg::MemoryRequest& s) {
  return Obj()
      .uint("request_id", s.request_id())
      .uint("kind", s.kind())
      .str("law", s.law().to_string())
      .str("config_hash", s.config_hash().to_string())
      .uint("width", s.width())
      .uint("samples", s.samples())
      .uint("lineage_id", s.lineage_id())
      .uint("iteration", s.iteration())
      .uint("transfer_id", s.transfer_id())
      .uint("checksum", s.checksum())
      .str("former_config_hash", s.former_config_hash().to_string())
      .done();
}
std::string to_json(const msg::MemoryReply& s) {
  return Obj()
      .uint("request_id", s.request_id())
      .boolean("ok", s.ok())
      .str("error", s.error().to_string())
      .uint("lineage_id", s.lineage_id())
      .uint("iteration", s.iteration())
      .uint("transfer_id", s.transfer_id())
      .uint("checksum", s.checksum())
      .boolean("fatal", s.fatal())
      .done();
}

void RateMeter::add(double t, std::uint64_t n) {
  if (n == 0) return;
  seen_.emplace_back(t, n);
  in_window_ += n;
  total_ += n;
}

double RateMeter::rate(double now) {
  while (!seen_.empty() && seen_.front().first < now - window_) {
    in_window_ -= seen_.front().second;
    seen_.pop_front();
  }
  if (seen_.empty()) return 0.0;
  // The samples after the first time in the window, over the time from it to the last.
  const double span = seen_.back().first - seen_.front().first;
  const std::uint64_t after_first = in_window_ - seen_.front().second;
  return span > 0 && after_first > 0 ? static_cast<double>(after_first) / span : 0.0;
}

}  // namespace pam::services::topic
