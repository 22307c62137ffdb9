// The config side of the plant backend registry (internal to common/config): one row per backend of
// services/plant/backend_registry.cpp, in keys_plant.cpp: its plant.backend name (the key's choices
// come from these rows) and its cross-key checks (validate()). pam_config sits below the plant
// service, so the registry cannot hand it its names: PlantBackendRegistry.TheNamesAreTheSchemaChoicesOfPlantBackend
// fails when the two differ.
#pragma once

#include <string>
#include <vector>

#include "config/experiment.hpp"

namespace pam::config {

struct BackendConfig {
  const char* name;  // plant.backend
  // The backend's cross-key checks (throws ConfigError through schema_detail::fail). nullptr = none.
  void (*check)(const Experiment& e);
};

// Every row, in the order of plant.backend's choices.
const std::vector<BackendConfig>& backend_configs();
// The row of a name, or nullptr.
const BackendConfig* find_backend_config(const std::string& name) noexcept;

// plant.backend gateway's checks (checks_gateway.cpp).
void check_gateway(const Experiment& e);

}  // namespace pam::config
