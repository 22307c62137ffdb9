// The one file of common/rig that reads the whole experiment: what the gateway and the emulated
// rig take of it (gateway.hpp's GatewaySetup, emulator.hpp's EmulatorSetup). The rest of common/rig
// takes these, or the gateway's own settings (config/specs.hpp).
#include "config/experiment.hpp"
#include "rig/emulator.hpp"
#include "rig/gateway.hpp"

namespace pam::rig {

GatewaySetup gateway_setup(const config::Experiment& e) {
  return {e.gateway, e.trial.period, e.plant.initial_state.x1, e.plant.pam, e.plant.valves};
}

EmulatorSetup emulator_setup(const config::Experiment& e) { return {e.gateway, e.plant, e.trial.period, e.trial.seed}; }

}  // namespace pam::rig
