#include "services/plant/backend_registry.hpp"

#include "services/plant/gateway_backend.hpp"
#include "services/plant/sim_backend.hpp"
#include "services/plant/sim_lag_backend.hpp"

namespace pam::services {
namespace {

template <class B>
std::unique_ptr<PlantBackend> make(const config::Experiment& e) {
  return std::make_unique<B>(e);
}

}  // namespace

const std::vector<BackendEntry>& plant_backends() {
  // One line per backend, in the order of plant.backend's choices (common/config/keys_plant.cpp).
  static const std::vector<BackendEntry> table{
      {"sim", make<SimBackend>},
      {"gateway", make<GatewayBackend>},
      {"sim_lag", make<SimLagBackend>},
  };
  return table;
}

std::vector<std::string> plant_backend_names() {
  std::vector<std::string> names;
  for (const BackendEntry& b : plant_backends()) names.emplace_back(b.name);
  return names;
}

std::unique_ptr<PlantBackend> make_backend(const config::Experiment& e) {
  for (const BackendEntry& b : plant_backends())
    if (e.plant_service.backend == b.name) return b.make(e);
  throw config::ConfigError("plant.backend",
                            "config: plant.backend = '" + e.plant_service.backend + "': no such backend");
}

}  // namespace pam::services
