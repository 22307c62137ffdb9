// pam-operator: what an operator sends to the plant. Today one action:
//   pam-operator clear-fault [--config FILE] [--domain N]
// clears a latched rig fault (sensor, homing, I/O) after the rig was inspected: it sends
// OperatorCommand on pam/<rig>/operator/command until pam-plant's trial/status no longer says
// SAFE with a rig fault, or 8 s pass. Exit 0: cleared (or nothing was latched), 1: no answer.
#include <spdlog/spdlog.h>

#include <chrono>

#include "bus/topics.hpp"
#include "pam_trialPubSubTypes.h"
#include "services/common/service_main.hpp"
#include "services/common/wire_enums.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

std::string g_action;

int run_operator(const config::Experiment& e, const ServiceOptions& o) {
  if (g_action != "clear-fault") {
    spdlog::error("unknown action '{}' (clear-fault)", g_action);
    return 2;
  }
  bus::DdsContext ctx(o.dds, "pam-operator");
  auto cmd_w = ctx.writer<msg::OperatorCommandPubSubType>(bus::topic::operator_command(), e.rig);
  auto status_r = ctx.reader<msg::TrialStatusPubSubType>(bus::topic::trial_status(), e.rig);
  msg::OperatorCommand c;
  c.request_id(static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count()));
  c.action(msg::OPERATOR_CLEAR_FAULT);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return util::seconds_since(t0); };
  auto is_latched = [](const msg::TrialStatus& s) {
    return s.state() == msg::PLANT_SAFE && latched_reason(s.safe_reason());
  };
  // 1. What the plant says now: trial/status is transient-local, so the history comes first, in
  //    bursts; the last sample once it has been quiet for 0.3 s is the current state. (Judging by
  //    the first burst read an old HOMING as "nothing latched", seen in a test.)
  msg::TrialStatus st;
  bool seen = false;
  double last_sample = 0.0;
  while (!g_stop && elapsed() < 3.0 && (!seen || elapsed() - last_sample < 0.3)) {
    ctx.wait(0.05);
    while (status_r.take(st)) {
      seen = true;
      last_sample = elapsed();
    }
  }
  if (!seen) {
    std::printf("pam-operator: rig '%s': no answer from pam-plant (is it running, same domain?)\n", e.rig.c_str());
    return 1;
  }
  if (!is_latched(st)) {
    std::printf("pam-operator: rig '%s': no latched fault (plant state %u)\n", e.rig.c_str(), st.state());
    return 0;
  }
  // 2. Clear it: send until the plant publishes a status that is not the latched fault. The first copy
  //    once the plant's reader has matched this writer (one written before is lost, and the next went
  //    out 0.5 s later), or after 0.5 s whatever the match says; then every 0.5 s.
  double sent = -1.0;
  const double asking = elapsed();
  while (!g_stop && elapsed() < 8.0) {
    if (sent < 0.0 ? cmd_w.matched() > 0 || elapsed() - asking > 0.5 : elapsed() - sent > 0.5) {
      cmd_w.write(c);
      sent = elapsed();
    }
    ctx.wait(0.05);
    while (status_r.take(st))
      if (!is_latched(st)) {
        std::printf("pam-operator: rig '%s': the latched fault is cleared (plant state %u)\n", e.rig.c_str(),
                    st.state());
        return 0;
      }
  }
  std::printf("pam-operator: rig '%s': the plant still reports a latched rig fault\n", e.rig.c_str());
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
