// The plant backends by name (plant.backend): an explicit table in backend_registry.cpp, not
// self-registering objects (pam_plant_core is a static library: the linker would drop them).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/experiment.hpp"
#include "services/plant/plant_backend.hpp"

namespace pam::services {

struct BackendEntry {
  const char* name;
  // configure: the backend, from the experiment (nothing opened yet: that is activate, open()).
  std::unique_ptr<PlantBackend> (*make)(const config::Experiment& e);
};

// Every backend, in the order of plant.backend's choices.
const std::vector<BackendEntry>& plant_backends();
std::vector<std::string> plant_backend_names();
// The backend plant.backend names. An unknown name (the schema lets none through) throws ConfigError.
std::unique_ptr<PlantBackend> make_backend(const config::Experiment& e);

}  // namespace pam::services
