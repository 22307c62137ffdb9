// pam-operator: what an operator sends to the plant. Today one action:
//   pam-operator clear-fault [--config FILE] [--domain N]
// clears a latched rig fault (sensor, homing, I/O) after the rig was inspected: it sends
// OperatorCommand on pam/<rig>/operator/command until pam-plant's trial/status no longer says
// SAFE with a rig fault, or 5 s pass. Exit 0: cleared (or nothing was latched), 1: no answer.
#include <spdlog/spdlog.h>

#include <chrono>

#include "dds/topics.hpp"
#include "pam_trialPubSubTypes.h"
#include "services/common/service_main.hpp"

namespace pam::services {
namespace {

std::string g_action;

int run_operator(const config::Experiment& e, const ServiceOptions& o) {
  if (g_action != "clear-fault") {
    spdlog::error("unknown action '{}' (clear-fault)", g_action);
    return 2;
  }
  bus::DdsContext ctx(o.dds, "pam-operator");
  auto cmd_w = ctx.writer<msg::OperatorCommandPubSubType>(bus::topic::operator_command(e.rig), "request");
  auto status_r = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(e.rig), "latched");
  msg::OperatorCommand c;
  c.request_id(static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count()));
  c.action(msg::OPERATOR_CLEAR_FAULT);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  msg::TrialStatus st;
  bool seen = false, latched = false;
  double sent = -1.0;
  while (!g_stop && elapsed() < 5.0) {
    if (elapsed() - sent > 0.5) {
      cmd_w.write(c);
      sent = elapsed();
    }
    ctx.wait(0.1);
    while (status_r.take(st)) {
      seen = true;
      latched = st.state() == msg::PLANT_SAFE && st.safe_reason() == msg::SAFE_RIG_FAULT;
    }
    if (seen && !latched && sent >= 0.0 && elapsed() - sent > 0.2) {
      std::printf("pam-operator: rig '%s': no latched fault now (plant state %u)\n", e.rig.c_str(), st.state());
      return 0;
    }
  }
  std::printf("pam-operator: rig '%s': %s\n", e.rig.c_str(),
              seen ? "the plant still reports a latched rig fault" : "no answer from pam-plant (is it running, same domain?)");
  return 1;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  return pam::services::service_main(
      argc, argv, "pam-operator", "operator actions on the rig (clear-fault)",
      [](CLI::App& app) { app.add_option("action", pam::services::g_action, "clear-fault")->required(); },
      pam::services::run_operator);
}
