// A dashboard built with pam-ilc's headers: the generated types and the project's DDS helper. It
// subscribes to a rig's plant/state with the `per_sample` profile and prints each sample as a CSV
// row, the same columns and number formats as pam_dynamic_subscriber (which needs no headers).
//
//   pam_typed_subscriber [--rig sim_rig] [--samples N] [--timeout SECONDS] [--idle SECONDS]
//     (domain: $PAM_DDS_DOMAIN; profiles file: $PAM_DDS_PROFILES, else deploy/profiles/pam_loopback.xml;
//      DDS Security: the identity $PAM_DDS_IDENTITY, else dashboard, of $PAM_KEYSTORE, else
//      ~/.local/state/pam-ilc/keys; PAM_SECURITY=off for a run with security.enabled=false)
//
// It stops after N samples, after --timeout, or once samples stopped coming for --idle seconds.
// Exit codes: 0 got N samples (or some, then idle), 1 none or a DDS error, 2 bad usage.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"

int main(int argc, char** argv) {
  std::string rig = "sim_rig";
  long samples = 10;
  double timeout = 30;
  double idle = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "pam_typed_subscriber [--rig sim_rig] [--samples N] [--timeout SECONDS] [--idle SECONDS]\n"
          "  prints a rig's plant/state as CSV rows (a dashboard built with pam-ilc's headers)\n"
          "  domain: $PAM_DDS_DOMAIN; profiles: $PAM_DDS_PROFILES; DDS Security: $PAM_KEYSTORE,\n"
          "  $PAM_DDS_IDENTITY (default dashboard), PAM_SECURITY=off for a run without security\n");
      return 0;
    }
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--rig")
      rig = v;
    else if (k == "--samples")
      samples = std::atol(v.c_str());
    else if (k == "--timeout")
      timeout = std::atof(v.c_str());
    else if (k == "--idle")
      idle = std::atof(v.c_str());
    else {
      std::fprintf(stderr, "pam_typed_subscriber: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (argc % 2 == 0) {
    std::fprintf(stderr, "pam_typed_subscriber: an option without a value\n");
    return 2;
  }
  try {
    // Profiles, participant profile (a dashboard host: pam_lan_dashboard), domain and network from the
    // environment (PAM_DDS_PROFILES, PAM_DDS_PARTICIPANT, PAM_DDS_DOMAIN, PAM_DDS_ADDRESS, PAM_DDS_PEERS).
    pam::bus::DdsOptions o;
    o.profiles_file = pam::bus::default_profiles_file();
    o.participant_profile = pam::bus::default_participant_profile();
    o.domain = pam::bus::default_domain();
    o.security = pam::bus::tool_security("dashboard");
    pam::bus::DdsContext ctx(o, "pam_typed_subscriber");
    auto state =
        ctx.reader<pam::msg::PlantStatePubSubType>(pam::bus::topic::plant_state(), rig);  // the row: name, profile
    std::printf("iteration,sample,t,x1,x2,flags\n");
    pam::msg::PlantState s;
    long got = 0;
    using clock = std::chrono::steady_clock;
    const auto end = clock::now() + std::chrono::duration<double>(timeout);
    auto last = clock::now();
    auto idled = [&] {
      return idle > 0 && got > 0 && std::chrono::duration<double>(clock::now() - last).count() > idle;
    };
    while (got < samples && clock::now() < end && !idled()) {
      ctx.wait(0.5);
      while (got < samples && state.take(s)) {
        std::printf("%lu,%llu,%.17g,%.17g,%.17g,%lu\n", static_cast<unsigned long>(s.iteration()),
                    static_cast<unsigned long long>(s.sample()), s.t(), s.x1(), s.x2(),
                    static_cast<unsigned long>(s.flags()));
        ++got;
        last = clock::now();
      }
    }
    std::fflush(stdout);
    if (got < samples && !(got > 0 && idled())) {
      std::fprintf(stderr, "pam_typed_subscriber: %ld of %ld samples within %g s\n", got, samples, timeout);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pam_typed_subscriber: %s\n", e.what());
    return 1;
  }
  return 0;
}
