#include "bus/security.hpp"

#include <openssl/asn1.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>

#include "bus/dds_context.hpp"

namespace pam::bus {

std::string default_keystore() {
  if (const char* k = std::getenv("PAM_KEYSTORE"); k && *k) return k;
  std::string state;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x)
    state = x;
  else if (const char* h = std::getenv("HOME"); h && *h)
    state = std::string(h) + "/.local/state";
  else
    throw DdsError(
        "dds: security is on and neither PAM_KEYSTORE nor HOME is set: say where the keystore is (PAM_KEYSTORE)");
  return state + "/pam-ilc/keys";
}

SecurityOptions tool_security(const std::string& fallback_identity) {
  SecurityOptions s;
  const char* env = std::getenv("PAM_SECURITY");
  const std::string v = env ? env : "";
  if (v.empty() || v == "on" || v == "1" || v == "true")
    s.enabled = true;
  else if (v == "off" || v == "0" || v == "false")
    s.enabled = false;
  else
    throw DdsError("dds: PAM_SECURITY = '" + v + "': on or off");
  const char* id = std::getenv("PAM_DDS_IDENTITY");
  s.identity = id && *id ? id : fallback_identity;
  if (s.enabled) s.keystore = default_keystore();
  return s;
}

namespace {
std::string keystore_of(const SecurityOptions& s) { return s.keystore.empty() ? default_keystore() : s.keystore; }
std::string identity_dir(const SecurityOptions& s) { return keystore_of(s) + "/identities/" + s.identity; }
// systemd's LoadCredential= folder, when it holds an identity (a key.pem).
std::string credentials_dir() {
  const char* c = std::getenv("CREDENTIALS_DIRECTORY");
  if (!c || !*c) return "";
  const std::string d = c;
  return ::access((d + "/key.pem").c_str(), F_OK) == 0 ? d : "";
}
}  // namespace

SecurityFiles security_files(const SecurityOptions& s) {
  SecurityFiles f;
  if (const std::string c = credentials_dir(); !c.empty()) {
    f = {c + "/ca.pem", c + "/governance.p7s", c + "/cert.pem", c + "/key.pem", c + "/permissions.p7s", c + "/crl.pem"};
    f.from_credentials = true;
    return f;
  }
  const std::string ks = keystore_of(s), id = identity_dir(s);
  f = {ks + "/ca/ca.pem", ks + "/governance.p7s",  id + "/cert.pem",
       id + "/key.pem",   id + "/permissions.p7s", ks + "/ca/crl.pem"};
  return f;
}

void check_security(const SecurityOptions& s) {
  if (!s.enabled) return;
  static const std::regex name("[A-Za-z0-9_-]{1,64}");
  if (!std::regex_match(s.identity, name))
    throw DdsError("dds: the security identity '" + s.identity +
                   "' is not a name of the keystore (letters, digits, '-', '_')");
  const SecurityFiles files = security_files(s);
  if (files.from_credentials) {  // systemd's LoadCredential= (deploy/systemd): the unit's own identity only
    for (const std::string& f : {files.ca, files.governance, files.cert, files.key, files.permissions})
      if (::access(f.c_str(), R_OK) != 0)
        throw DdsError("dds: security is on and the unit's credentials (CREDENTIALS_DIRECTORY) lack " + f +
                       ": its LoadCredential= lines name ca.pem, governance.p7s, cert.pem, key.pem and "
                       "permissions.p7s (deploy/systemd)");
    return;
  }
  const std::string ks = keystore_of(s);
  if (::access(ks.c_str(), F_OK) != 0)
    throw DdsError("dds: security is on (security.enabled) but there is no keystore at " + ks +
                   ": create it with 'deploy/pamctl keys init' (pamctl up and run do it), point PAM_KEYSTORE at "
                   "yours, or run without security (--set security.enabled=false)");
  const std::string id = identity_dir(s);
  for (const std::string& f :
       {ks + "/ca/ca.pem", ks + "/governance.p7s", id + "/cert.pem", id + "/key.pem", id + "/permissions.p7s"}) {
    if (::access(f.c_str(), R_OK) != 0)
      throw DdsError(
          "dds: security is on but " + f + " cannot be read" +
          (::access(id.c_str(), F_OK) != 0
               ? " (the keystore has no identity '" + s.identity + "'; a dashboard's: pamctl keys add-dashboard NAME)"
               : " (an incomplete keystore: pamctl keys rotate makes a new one)"));
  }
}

void apply_security(const SecurityOptions& s, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  if (!s.enabled) return;
  const SecurityFiles f = security_files(s);
  auto& p = qos.properties().properties();
  auto set = [&](const char* k, const std::string& v) { p.emplace_back(k, "file://" + v); };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", f.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", f.cert);
  set("dds.sec.auth.builtin.PKI-DH.private_key", f.key);
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", f.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", f.permissions);
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  if (::access(f.crl.c_str(), R_OK) == 0) set("dds.sec.auth.builtin.PKI-DH.identity_crl", f.crl);
}

std::string expiry_warning(const SecurityOptions& s, double days) {
  if (!s.enabled) return "";
  const std::string path = security_files(s).cert;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return "";
  X509* cert = PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (!cert) return "";
  int left_days = 0, left_seconds = 0;
  const bool ok = ASN1_TIME_diff(&left_days, &left_seconds, nullptr, X509_get0_notAfter(cert)) == 1;
  X509_free(cert);
  if (!ok) return "";
  const double left = left_days + left_seconds / 86400.0;
  if (left >= days) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.1f", std::abs(left));
  return "dds: the certificate of identity '" + s.identity + "' (" + path + ") " +
         (left < 0 ? std::string("expired ") + b + " days ago: peers refuse it"
                   : std::string("expires in ") + b + " days") +
         "; renew it with 'pamctl keys renew " + s.identity + "' where the CA's key is, then restart";
}

}  // namespace pam::bus
