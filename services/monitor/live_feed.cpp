#include "services/monitor/live_feed.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace pam::services {

namespace {
constexpr double kStatusEvery = 1.0;  // [s] the status goes out at least this often (ages change)
}  // namespace

LiveFeed::LiveFeed(LiveSettings s) : settings_(std::move(s)), decimator_(settings_.samples, settings_.points) {
  rows_.reserve(settings_.points);
}

void LiveFeed::add(const TelemetrySample& s) {
  const bool fresh = !have_ || s.iteration != iteration_ || s.sample < last_sample_;  // new iteration, or a rerun
  if (fresh) {
    have_ = true;
    iteration_ = s.iteration;
    max_abs_s_phi_ = 0;
  }
  last_sample_ = s.sample;
  if (std::isfinite(s.row.s_phi)) max_abs_s_phi_ = std::max(max_abs_s_phi_, std::abs(s.row.s_phi));
  const bool kept = decimator_.keep(s.sample);
  const bool last = s.sample + 1 >= settings_.samples;  // so the iteration's end is shown even between kept rows
  if (!fresh && !kept && !last) return;
  const std::lock_guard<std::mutex> lock(m_);
  if (fresh) {
    ++generation_;
    gen_iteration_ = s.iteration;
    rows_.clear();  // keeps the capacity reserved for `points` rows: no allocation here
  }
  if (kept && rows_.size() < settings_.points) {
    const sim::TraceSample& r = s.row;
    rows_.push_back({s.sample, r.t, r.x1, r.x1d, r.x2, r.x2d, r.e1, r.e2, r.u, r.u_l, r.u_r, r.s_phi});
  }
  latest_sample_ = s.sample;
  latest_t_ = s.row.t;
  iteration_max_abs_s_phi_ = max_abs_s_phi_;
}

void LiveFeed::summary(const math::IterationMetrics& m, bool recomputed) {
  const Summary v{m.J,
                  m.max_abs_e1,
                  m.max_abs_e1_after_settle,
                  m.rms_e1,
                  m.max_abs_u,
                  m.rms_u,
                  m.constraint_ok,
                  m.theorem_bound_ok,
                  m.valve_clipped_samples,
                  recomputed};
  const std::lock_guard<std::mutex> lock(m_);
  summaries_[m.iteration] = v;
  while (summaries_.size() > settings_.max_summaries) summaries_.erase(summaries_.begin());
  ++summaries_version_;
}

void LiveFeed::plant(const PlantView& p) {
  const std::lock_guard<std::mutex> lock(m_);
  plant_ = p;
  ++status_version_;
}

void LiveFeed::store(const StoreView& s) {
  const std::lock_guard<std::mutex> lock(m_);
  store_ = s;
  ++status_version_;
}

void LiveFeed::health(const HealthView& h, double now) {
  const std::lock_guard<std::mutex> lock(m_);
  Service& s = services_[h.service];
  s.pid = h.pid;
  s.iteration = h.iteration;
  s.last_seen = now;
  if (h.kind == 1) {
    ++s.events;
    s.last_event = h.message;
  } else if (h.kind == 2) {
    ++s.faults;
    s.last_fault = h.message;
  }
  ++status_version_;
}

void LiveFeed::monitor_counts(std::uint64_t gaps, std::uint64_t mismatches) {
  const std::lock_guard<std::mutex> lock(m_);
  if (gaps == gaps_ && mismatches == mismatches_) return;
  gaps_ = gaps;
  mismatches_ = mismatches;
  ++status_version_;
}

bool LiveFeed::try_join() {
  std::size_t n = clients_.load();
  do {
    if (n >= settings_.max_clients) return false;
  } while (!clients_.compare_exchange_weak(n, n + 1));
  return true;
}

void LiveFeed::leave() { clients_.fetch_sub(1); }

void LiveFeed::write_meta(JsonWriter& w) const {
  const LiveSettings& s = settings_;
  w.key("meta").begin_object();
  w.field("rig", s.rig).field("law", s.law).field("period", s.period).field("samples", s.samples);
  w.field("iterations", s.iterations);
  w.field("duration", static_cast<double>(s.samples) * s.period).field("b_s", s.b_s);
  w.field("settle_time", s.settle_time).field("points", s.points).field("stride", decimator_.stride());
  w.field("max_clients", static_cast<std::uint64_t>(s.max_clients)).field("rate", s.rate);
  w.end_object();
}

LiveFeed::Delta LiveFeed::take_delta(FeedCursor& c, double now) const {
  Delta d;
  const std::lock_guard<std::mutex> lock(m_);
  d.generation = generation_;
  d.iteration = gen_iteration_;
  d.reset = c.generation != generation_ || !c.meta;
  const std::size_t from = d.reset ? 0 : std::min<std::size_t>(c.rows, rows_.size());
  d.rows_new = d.reset || from < rows_.size();
  if (d.rows_new) d.rows.assign(rows_.begin() + static_cast<std::ptrdiff_t>(from), rows_.end());
  c.generation = generation_;
  c.rows = rows_.size();
  d.progress_new = d.reset || c.progress != latest_sample_;
  d.latest_sample = latest_sample_;
  d.latest_t = latest_t_;
  d.j_so_far = iteration_max_abs_s_phi_;
  c.progress = latest_sample_;
  d.summaries_new = c.summaries != summaries_version_ || !c.meta;
  if (d.summaries_new) d.summaries.assign(summaries_.begin(), summaries_.end());
  c.summaries = summaries_version_;
  d.status_new = c.status != status_version_ || now - c.status_at >= kStatusEvery || !c.meta;
  if (d.status_new) {
    d.services = services_;
    d.plant = plant_;
    d.store = store_;
    d.gaps = gaps_;
    d.mismatches = mismatches_;
    c.status = status_version_;
    c.status_at = now;
  }
  d.meta = !c.meta;
  c.meta = true;
  return d;
}

std::optional<std::string> LiveFeed::update(FeedCursor& c, double now) const {
  const Delta d = take_delta(c, now);
  if (!d.any()) return std::nullopt;
  JsonWriter w;
  w.begin_object();
  if (d.meta) write_meta(w);
  w.field("generation", d.generation).field("iteration", d.iteration);
  if (d.rows_new) write_rows(w, d);
  if (d.progress_new) {
    w.key("progress").begin_object();
    w.field("sample", d.latest_sample).field("t", d.latest_t).field("J_so_far", d.j_so_far);
    w.end_object();
  }
  if (d.summaries_new) write_summaries(w, d);
  if (d.status_new) write_status(w, d, now);
  w.end_object();
  return w.take();
}

void LiveFeed::write_rows(JsonWriter& w, const Delta& d) {
  w.field("reset", d.reset);
  w.key("rows").begin_object();
  const auto column = [&](const char* name, auto get) {
    w.key(name).begin_array();
    for (const LiveRow& r : d.rows) w.value(get(r));
    w.end_array();
  };
  column("sample", [](const LiveRow& r) { return r.sample; });
  column("t", [](const LiveRow& r) { return r.t; });
  column("x1", [](const LiveRow& r) { return r.x1; });
  column("x1d", [](const LiveRow& r) { return r.x1d; });
  column("x2", [](const LiveRow& r) { return r.x2; });
  column("x2d", [](const LiveRow& r) { return r.x2d; });
  column("e1", [](const LiveRow& r) { return r.e1; });
  column("e2", [](const LiveRow& r) { return r.e2; });
  column("u", [](const LiveRow& r) { return r.u; });
  column("u_l", [](const LiveRow& r) { return r.u_l; });
  column("u_r", [](const LiveRow& r) { return r.u_r; });
  column("s_phi", [](const LiveRow& r) { return r.s_phi; });
  w.end_object();
}

void LiveFeed::write_summaries(JsonWriter& w, const Delta& d) {
  w.key("summary").begin_object();
  const auto column = [&](const char* name, auto get) {
    w.key(name).begin_array();
    for (const auto& [k, s] : d.summaries) w.value(get(k, s));
    w.end_array();
  };
  column("iteration", [](std::uint32_t k, const Summary&) { return k; });
  column("J", [](std::uint32_t, const Summary& s) { return s.J; });
  column("max_abs_e1", [](std::uint32_t, const Summary& s) { return s.max_abs_e1; });
  column("e1_after_settle", [](std::uint32_t, const Summary& s) { return s.e1_after_settle; });
  column("rms_e1", [](std::uint32_t, const Summary& s) { return s.rms_e1; });
  column("max_abs_u", [](std::uint32_t, const Summary& s) { return s.max_abs_u; });
  column("rms_u", [](std::uint32_t, const Summary& s) { return s.rms_u; });
  column("constraint_ok", [](std::uint32_t, const Summary& s) { return s.constraint_ok; });
  column("theorem_ok", [](std::uint32_t, const Summary& s) { return s.theorem_ok; });
  column("clipped", [](std::uint32_t, const Summary& s) { return s.clipped; });
  column("recomputed", [](std::uint32_t, const Summary& s) { return s.recomputed; });
  w.end_object();
}

void LiveFeed::write_status(JsonWriter& w, const Delta& d, double now) const {
  w.key("status").begin_object();
  w.key("services").begin_array();
  for (const auto& [name, s] : d.services) {
    const double age = now - s.last_seen;
    w.begin_object();
    w.field("name", name).field("pid", s.pid).field("alive", age < settings_.silent_after).field("age", age);
    w.field("iteration", s.iteration).field("events", s.events).field("faults", s.faults);
    w.field("last_event", s.last_event).field("last_fault", s.last_fault);
    w.end_object();
  }
  w.end_array();
  w.key("plant");
  if (d.plant) {
    w.begin_object();
    w.field("state", plant_state_name(d.plant->state)).field("iteration", d.plant->iteration);
    w.field("samples_done", d.plant->samples_done).field("samples_total", d.plant->samples_total);
    w.field("late", d.plant->late).field("dropped", d.plant->dropped).field("safe_events", d.plant->safe_events);
    w.field("safe_reason", safe_reason_name(d.plant->safe_reason)).field("clipped", d.plant->clipped);
    w.end_object();
  } else {
    w.null();
  }
  w.key("store");
  if (d.store) {
    w.begin_object();
    w.field("database", d.store->database).field("lineages", d.store->lineages).field("lineage", d.store->lineage_id);
    w.field("latest_iteration", d.store->latest_iteration).field("latest_bytes", d.store->latest_bytes);
    w.field("commits", d.store->commits).field("rejected_chunks", d.store->rejected_chunks);
    w.field("quarantined", d.store->quarantined);
    w.end_object();
  } else {
    w.null();
  }
  w.key("monitor").begin_object();
  w.field("gaps", d.gaps)
      .field("mismatches", d.mismatches)
      .field("clients", static_cast<std::uint64_t>(clients_.load()));
  w.end_object();
  w.end_object();
}

std::string LiveFeed::snapshot(double now) const {
  FeedCursor fresh;
  return *update(fresh, now);
}

}  // namespace pam::services
