// The topic tools behind `pamctl topics`, `pamctl echo TOPIC` and `pamctl hz TOPIC` (in the spirit of
// `ros2 topic list/echo/hz`): the catalogue of a rig's topics, each sample as one JSON line, and a
// rate meter. Apart from DDS: topic_app.cpp subscribes and feeds these.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pam::services::topic {

struct TopicInfo {
  std::string what;     // plant/state: the <what> of pam/<rig>/<what>
  std::string type;     // pam::msg::PlantState
  std::string profile;  // the reader profile of deploy/profiles/pam_loopback.xml
  bool dashboard;       // readable by the dashboard identity (deploy/security/access.conf)
  bool recorded;        // in a recording by default (the dashboard's topics and the plant's commands)
};

// Every topic of a rig, in a fixed order: the rows of common/bus/topic_table.hpp.
const std::vector<TopicInfo>& catalog();

// A topic by its full name (pam/sim_rig/plant/state) or its short one (plant/state, with `rig`):
// the catalogue's entry and the full name. nullopt for a name that is not a pam-ilc topic.
std::optional<std::pair<TopicInfo, std::string>> resolve(const std::string& name, const std::string& rig);

// One sample as JSON: CdrJson (cdr_json.hpp), from its CDR bytes and its idl/ description.

// Samples per second over the last `window` seconds (since the first sample while the meter is younger).
class RateMeter {
 public:
  explicit RateMeter(double window = 2.0) : window_(window) {}
  void add(double t) { add(t, 1); }
  // `n` samples seen at time t (published since the last look: a reader's history may have kept
  // fewer, hz counts them from the writers' sequence numbers).
  void add(double t, std::uint64_t n);
  // The rate at time `now` (0 with fewer than two samples in the window).
  double rate(double now);
  std::uint64_t total() const noexcept { return total_; }

 private:
  double window_;
  std::deque<std::pair<double, std::uint64_t>> seen_;  // (time, samples then)
  std::uint64_t in_window_ = 0;
  std::uint64_t total_ = 0;
  double first_ = 0.0;         // the first sample's time
  std::uint64_t first_n_ = 0;  // how many the first look counted
};

}  // namespace pam::services::topic
