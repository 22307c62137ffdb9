#include "services/topic/topic_tool.hpp"

#include "bus/topic_table.hpp"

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

void RateMeter::add(double t, std::uint64_t n) {
  if (n == 0) return;
  if (total_ == 0) {
    first_ = t;
    first_n_ = n;
  }
  seen_.emplace_back(t, n);
  in_window_ += n;
  total_ += n;
}

double RateMeter::rate(double now) {
  while (!seen_.empty() && seen_.front().first <= now - window_) {
    in_window_ -= seen_.front().second;
    seen_.pop_front();
  }
  if (seen_.empty()) return 0.0;
  // A meter as old as its window: the samples of the last `window` seconds over the window, so that a
  // writer that stopped shows a falling rate (the span from the first arrival to the last kept showing
  // the rate it had, up to 2 s after its last sample). Younger: the samples after the first look over
  // the time since it (the first look also counts what was published before this reader matched).
  if (now - first_ >= window_) return static_cast<double>(in_window_) / window_;
  const double span = now - first_;
  const std::uint64_t after_first = total_ - first_n_;
  return span > 0 && after_first > 0 ? static_cast<double>(after_first) / span : 0.0;
}

}  // namespace pam::services::topic
