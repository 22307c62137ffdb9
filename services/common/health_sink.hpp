// Where a core reports its health, apart from DDS: alive once a second, events and faults when
// they happen. HealthPublisher (health.hpp) puts it on pam/<rig>/health; tests record it.
#pragma once

#include <cstdint>
#include <string>

namespace pam::services {

class HealthSink {
 public:
  virtual ~HealthSink() = default;
  // An alive message if a second has passed since the last one.
  virtual void tick(std::uint32_t iteration) = 0;
  // Logged (info) and published: something worth a line on a dashboard.
  virtual void event(std::uint32_t iteration, const std::string& text) = 0;
  // Logged (warning) and published: something went wrong.
  virtual void fault(std::uint32_t iteration, const std::string& text) = 0;
};

}  // namespace pam::services
