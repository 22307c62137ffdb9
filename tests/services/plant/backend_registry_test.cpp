// The plant backends by name: every name of the registry makes its backend, the names are the
// schema's choices for plant.backend, and an unknown name is a ConfigError naming the key.
#include "services/plant/backend_registry.hpp"

#include <gtest/gtest.h>

#include <string>

#include "config/experiment_config.hpp"

namespace pam::services {
namespace {

TEST(PlantBackendRegistry, ListsSimGatewayAndSimLagInThisOrder) {
  EXPECT_EQ(plant_backend_names(), (std::vector<std::string>{"sim", "gateway", "sim_lag"}));
}

TEST(PlantBackendRegistry, MakesEachBackendByItsName) {
  for (const std::string& name : plant_backend_names()) {
    std::vector<std::string> o{"plant.backend=" + name};
    if (name == "gateway") {  // nothing connects before open()
      o.push_back("plant.clock=realtime");
      o.push_back("gateway.module_watchdog_register=4096");
    }
    const config::Experiment e = config::load_experiment("", o);
    const auto b = make_backend(e);
    ASSERT_TRUE(b) << name;
    EXPECT_EQ(std::string(b->name()), name);
  }
}

TEST(PlantBackendRegistry, TheNamesAreTheSchemaChoicesOfPlantBackend) {
  std::string expected = "one of ";
  for (const std::string& name : plant_backend_names()) expected += (expected.size() > 7 ? ", " : "") + name;
  bool found = false;
  for (const config::ParamInfo& p : config::experiment_schema()) {
    if (p.key != "plant.backend") continue;
    found = true;
    EXPECT_EQ(p.range, expected);
    EXPECT_EQ(p.default_value, "sim");
  }
  EXPECT_TRUE(found);
}

TEST(PlantBackendRegistry, AnUnknownNameIsAConfigErrorNamingTheKey) {
  config::Experiment e = config::load_experiment("", {});
  e.plant_service.backend = "ethercat";  // past the schema, which would refuse it
  try {
    (void)make_backend(e);
    FAIL() << "no error";
  } catch (const config::ConfigError& err) {
    EXPECT_EQ(err.key(), "plant.backend");
    EXPECT_EQ(std::string(err.what()), "config: plant.backend = 'ethercat': no such backend");
  }
}

TEST(PlantBackendRegistry, TheSchemaRefusesAnUnknownName) {
  try {
    (void)config::load_experiment("", {"plant.backend=ethercat"});
    FAIL() << "no error";
  } catch (const config::ConfigError& err) {
    EXPECT_EQ(std::string(err.what()),
              "config: plant.backend = 'ethercat': not accepted; accepted: one of sim, gateway, sim_lag");
  }
}

}  // namespace
}  // namespace pam::services
