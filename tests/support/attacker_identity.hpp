// The identity of a test tool that attacks a live run (pam_intruder, pam_forge): --identity none (a
// plain participant, no certificate) or an identity of --keystore (default $PAM_KEYSTORE), on the
// run's domain (PAM_DDS_DOMAIN).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "bus/dds_context.hpp"

namespace pam::test {

struct AttackerIdentity {
  std::string identity = "none", keystore;
  void add_to(CLI::App& app) {
    app.add_option("--identity", identity, "none (no certificate) or an identity of --keystore");
    app.add_option("--keystore", keystore, "keystore (default $PAM_KEYSTORE)");
  }
  bus::DdsOptions dds() const {
    bus::DdsOptions o;
    o.domain = bus::default_domain();
    if (identity != "none") {
      o.security.enabled = true;
      o.security.identity = identity;
      o.security.keystore = keystore;
    }
    return o;
  }
};

}  // namespace pam::test
