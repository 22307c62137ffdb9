// DDS Security for a pam-ilc participant: the builtin plugins of Fast DDS 2.9 (PKI-DH
// authentication, Access-Permissions, AES-GCM-GMAC) with one identity of the project's keystore
// (deploy/security/pam-keys, run as `pamctl keys`). The keystore's layout:
//   KEYSTORE/ca/ca.pem                           the CA of every identity and signed document
//   KEYSTORE/ca/crl.pem                          the revoked certificates (pamctl keys revoke), when there
//   KEYSTORE/governance.p7s                      the domain rules (who may join, what is protected)
//   KEYSTORE/identities/NAME/{cert.pem,key.pem,permissions.p7s}
// Who may read and write which topic: deploy/security/access.conf.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>

namespace pam::bus {

struct SecurityOptions {
  bool enabled = false;  // the services take it from the experiment (security.enabled, default true)
  std::string keystore;  // empty: default_keystore()
  std::string identity;  // plant, controller, memory, monitor, operator, dashboard, or an added dashboard
};

// $PAM_KEYSTORE if set, else ${XDG_STATE_HOME:-$HOME/.local/state}/pam-ilc/keys.
std::string default_keystore();

// For the project's tools and example dashboards: on unless $PAM_SECURITY is "off" (or "0",
// "false"), the identity $PAM_DDS_IDENTITY (default `fallback_identity`), the keystore
// default_keystore(). Throws DdsError for another value of PAM_SECURITY.
SecurityOptions tool_security(const std::string& fallback_identity = "dashboard");

// The files an identity needs, each checked readable; throws DdsError naming the first one that
// is not and how to make it (pamctl keys init / add-dashboard). Does nothing when !enabled.
void check_security(const SecurityOptions& s);

// A warning when the identity's certificate expires within `days` (or has expired): what it says
// and the command that renews it; empty otherwise, or when !enabled or the file cannot be read
// (check_security says that).
std::string expiry_warning(const SecurityOptions& s, double days = 30.0);

// The files a participant's security reads: the keystore's (KEYSTORE/ca/ca.pem, governance.p7s,
// identities/NAME/...), or, under systemd with LoadCredential= (deploy/systemd: each unit gets
// only its own identity, the keystore stays root's), $CREDENTIALS_DIRECTORY/{ca.pem,
// governance.p7s, cert.pem, key.pem, permissions.p7s, crl.pem} when it holds a key.pem.
struct SecurityFiles {
  std::string ca, governance, cert, key, permissions, crl;
  bool from_credentials = false;
};
SecurityFiles security_files(const SecurityOptions& s);

// Sets the participant's dds.sec.* properties for that identity (after check_security), the
// revocation list among them when the keystore has one (every participant then refuses a revoked
// identity, and a revoked one cannot start).
void apply_security(const SecurityOptions& s, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace pam::bus
