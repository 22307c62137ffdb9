// DDS Security of a participant (common/bus/security.hpp) with a keystore made by pamctl keys:
// the checks and their messages, the properties, and what the access control does between real
// participants: the owner of a topic reaches its reader, an identity without the right cannot
// even make the writer, and a participant without a certificate gets nothing.
#include "bus/security.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"

using namespace pam;
namespace fs = std::filesystem;

namespace {

// One keystore for the whole binary, made by the project's script.
const std::string& keystore() {
  static const std::string dir = [] {
    const std::string d = std::string(PAM_TEST_DATA_DIR) + "/keystore-test";
    fs::remove_all(d);
    const std::string cmd = std::string(PAM_KEYS_SCRIPT) + " init --quiet --keystore " + d;
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot make the test keystore: " + cmd);
    return d;
  }();
  return dir;
}

bus::SecurityOptions secure(const std::string& identity) {
  bus::SecurityOptions s;
  s.enabled = true;
  s.keystore = keystore();
  s.identity = identity;
  return s;
}

bus::DdsOptions options(const bus::SecurityOptions& s) {
  bus::DdsOptions o;
  o.domain = 75;  // a domain of its own
  o.security = s;
  return o;
}

std::string error_of(const bus::SecurityOptions& s) {
  try {
    bus::check_security(s);
  } catch (const bus::DdsError& e) {
    return e.what();
  }
  return "";
}

template <typename W>
bool wait_matched(W& w, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (w.matched() == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return w.matched() > 0;
}

}  // namespace

TEST(Security, OffChecksNothing) {
  bus::SecurityOptions s;
  s.keystore = "/nonexistent";
  EXPECT_EQ(error_of(s), "");
}

TEST(Security, AMissingKeystoreSaysHowToMakeOne) {
  auto s = secure("plant");
  s.keystore = "/nonexistent/keys";
  const std::string e = error_of(s);
  EXPECT_NE(e.find("no keystore at /nonexistent/keys"), std::string::npos) << e;
  EXPECT_NE(e.find("pamctl keys init"), std::string::npos) << e;
  EXPECT_NE(e.find("security.enabled=false"), std::string::npos) << e;
}

TEST(Security, AnUnknownIdentityNamesAddDashboard) {
  const std::string e = error_of(secure("nobody"));
  EXPECT_NE(e.find("no identity 'nobody'"), std::string::npos) << e;
  EXPECT_NE(e.find("add-dashboard"), std::string::npos) << e;
  EXPECT_NE(error_of(secure("../plant")).find("not a name"), std::string::npos);
}

TEST(Security, AnIncompleteKeystoreIsSaid) {
  const std::string d = std::string(PAM_TEST_DATA_DIR) + "/keystore-incomplete";
  fs::remove_all(d);
  fs::copy(keystore(), d, fs::copy_options::recursive);
  fs::remove(d + "/identities/memory/key.pem");
  auto s = secure("memory");
  s.keystore = d;
  const std::string e = error_of(s);
  EXPECT_NE(e.find("identities/memory/key.pem cannot be read"), std::string::npos) << e;
  EXPECT_NE(e.find("pamctl keys rotate"), std::string::npos) << e;
  s.identity = "plant";
  EXPECT_EQ(error_of(s), "");
}

TEST(Security, TheBuiltinPluginsWithTheIdentitysFiles) {
  eprosima::fastdds::dds::DomainParticipantQos q;
  bus::apply_security(secure("controller"), q);
  std::map<std::string, std::string> p;  // the dds.sec.* ones (Fast DDS sets a few of its own)
  for (const auto& kv : q.properties().properties())
    if (kv.name().rfind("dds.sec.", 0) == 0) p[kv.name()] = kv.value();
  EXPECT_EQ(p.size(), 10u);  // nine, and the revocation list (issue 26)
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.identity_crl"], "file://" + keystore() + "/ca/crl.pem");
  EXPECT_EQ(p["dds.sec.auth.plugin"], "builtin.PKI-DH");
  EXPECT_EQ(p["dds.sec.access.plugin"], "builtin.Access-Permissions");
  EXPECT_EQ(p["dds.sec.crypto.plugin"], "builtin.AES-GCM-GMAC");
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.private_key"], "file://" + keystore() + "/identities/controller/key.pem");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.permissions"],
            "file://" + keystore() + "/identities/controller/permissions.p7s");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.governance"], "file://" + keystore() + "/governance.p7s");
  eprosima::fastdds::dds::DomainParticipantQos off;
  bus::SecurityOptions none;
  bus::apply_security(none, off);
  for (const auto& kv : off.properties().properties()) EXPECT_NE(kv.name().rfind("dds.sec.", 0), 0u) << kv.name();
}

TEST(Security, ToolsTakeTheDashboardUnlessTold) {
  ::setenv("PAM_KEYSTORE", "/some/keys", 1);
  ::unsetenv("PAM_SECURITY");
  ::unsetenv("PAM_DDS_IDENTITY");
  auto s = bus::tool_security();
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.identity, "dashboard");
  EXPECT_EQ(s.keystore, "/some/keys");
  ::setenv("PAM_DDS_IDENTITY", "wall-screen", 1);
  EXPECT_EQ(bus::tool_security().identity, "wall-screen");
  ::setenv("PAM_SECURITY", "off", 1);
  EXPECT_FALSE(bus::tool_security().enabled);
  ::setenv("PAM_SECURITY", "maybe", 1);
  EXPECT_THROW(bus::tool_security(), bus::DdsError);
  ::unsetenv("PAM_SECURITY");
  ::unsetenv("PAM_DDS_IDENTITY");
  ::unsetenv("PAM_KEYSTORE");
}

TEST(Security, ThePlantsStateReachesTheControllerAndNobodyElseWritesIt) {
  bus::DdsContext plant(options(secure("plant")), "test-plant");
  bus::DdsContext controller(options(secure("controller")), "test-controller");
  const std::string topic = bus::topic::plant_loop_state("sec-test");
  auto w = plant.writer<msg::PlantStatePubSubType>(topic, "per_sample");
  auto r = controller.reader<msg::PlantStatePubSubType>(topic, "per_sample");
  ASSERT_TRUE(wait_matched(w, 15)) << "two authenticated participants did not match";
  msg::PlantState s;
  s.sample(7);
  s.x1(0.25);
  msg::PlantState got;
  bool received = false;
  for (int i = 0; i < 200 && !received; ++i) {
    w.write(s);
    controller.wait(0.05);
    received = r.take(got);
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.sample(), 7u);
  EXPECT_EQ(got.x1(), 0.25);
  // The controller may not write the plant's state: the writer is refused where it is made.
  EXPECT_THROW(controller.writer<msg::PlantStatePubSubType>(topic, "per_sample"), bus::DdsError);
  // A dashboard may read the same states on plant/state, not the controller's (it would hold their
  // writer's key), and never write a valve command.
  bus::DdsContext dashboard(options(secure("dashboard")), "test-dashboard");
  EXPECT_THROW(dashboard.reader<msg::PlantStatePubSubType>(topic, "per_sample"), bus::DdsError);
  EXPECT_NO_THROW(dashboard.reader<msg::PlantStatePubSubType>(bus::topic::plant_state("sec-test"), "per_sample"));
  EXPECT_THROW(dashboard.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(), "sec-test"), bus::DdsError);
}

TEST(Security, AParticipantWithoutACertificateGetsNothing) {
  bus::DdsContext plant(options(secure("plant")), "test-plant");
  bus::DdsContext intruder(options(bus::SecurityOptions{}), "test-intruder");
  auto w = plant.writer<msg::PlantStatePubSubType>(bus::topic::plant_state(), "sec-test-2");
  auto commands = plant.reader<msg::ValveCommandPubSubType>(bus::topic::valve_command(), "sec-test-2");
  auto r = intruder.reader<msg::PlantStatePubSubType>(bus::topic::plant_state(), "sec-test-2");
  auto forged = intruder.writer<msg::ValveCommandPubSubType>(bus::topic::valve_command(), "sec-test-2");
  msg::PlantState s, got;
  msg::ValveCommand c, got_c;
  c.u_l(10.0);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);  // discovery of plain peers: < 1 s
  std::size_t received = 0, applied = 0;
  while (std::chrono::steady_clock::now() < end) {
    w.write(s);
    forged.write(c);
    intruder.wait(0.02);
    while (r.take(got)) ++received;
    while (commands.take(got_c)) ++applied;
  }
  EXPECT_EQ(w.matched(), 0u);
  EXPECT_EQ(forged.matched(), 0u);
  EXPECT_EQ(received, 0u);
  EXPECT_EQ(applied, 0u);
}

namespace {
// A keystore of its own, made by the project's script (with `env` before it, e.g. PAM_KEYS_DAYS=10).
std::string make_keystore(const std::string& name, const std::string& env = "") {
  const std::string d = std::string(PAM_TEST_DATA_DIR) + "/" + name;
  fs::remove_all(d);
  fs::remove_all(d + ".ca");
  const std::string cmd = env + " " + std::string(PAM_KEYS_SCRIPT) + " init --quiet --keystore " + d;
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot make a keystore: " + cmd);
  return d;
}
bus::SecurityOptions secure_in(const std::string& ks, const std::string& identity) {
  bus::SecurityOptions s = secure(identity);
  s.keystore = ks;
  return s;
}
}  // namespace

// Issue 26: `pamctl keys revoke dashboard`, and a participant with a copy of the dashboard's files
// taken before (a stolen laptop) gets nothing from the plant, whose keystore now has the CRL; a
// dashboard identity that was not revoked still reads.
TEST(Security, ARevokedIdentityIsRefused) {
  const std::string ks = make_keystore("keystore-revoke");
  const std::string stolen = ks + "-stolen";
  fs::remove_all(stolen);
  fs::copy(ks, stolen, fs::copy_options::recursive);
  const std::string revoke = std::string(PAM_KEYS_SCRIPT) + " revoke dashboard --quiet --keystore " + ks;
  ASSERT_EQ(std::system(revoke.c_str()), 0) << revoke;
  ASSERT_TRUE(fs::exists(ks + "/ca/crl.pem"));
  EXPECT_FALSE(fs::exists(ks + "/identities/dashboard")) << "the revoked identity stays in the keystore";
  bus::DdsContext plant(options(secure_in(ks, "plant")), "test-plant");
  bus::DdsContext controller(options(secure_in(ks, "controller")), "test-controller");
  bus::DdsContext thief(options(secure_in(stolen, "dashboard")), "test-thief");
  // The controller's states and the dashboards' copy of them, which the stolen identity may read.
  auto w = plant.writer<msg::PlantStatePubSubType>(bus::topic::plant_loop_state("sec-revoke"), "per_sample");
  auto view = plant.writer<msg::PlantStatePubSubType>(bus::topic::plant_state("sec-revoke"), "per_sample");
  auto good = controller.reader<msg::PlantStatePubSubType>(bus::topic::plant_loop_state("sec-revoke"), "per_sample");
  auto bad = thief.reader<msg::PlantStatePubSubType>(bus::topic::plant_state("sec-revoke"), "per_sample");
  ASSERT_TRUE(wait_matched(w, 15)) << "the controller did not match";
  msg::PlantState st, got;
  std::size_t to_controller = 0, to_thief = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  while (std::chrono::steady_clock::now() < end) {
    w.write(st);
    view.write(st);
    plant.wait(0.02);
    while (good.take(got)) ++to_controller;
    while (bad.take(got)) ++to_thief;
  }
  EXPECT_GT(to_controller, 0u);
  EXPECT_EQ(to_thief, 0u) << "a revoked identity read the plant's state";
  EXPECT_EQ(w.matched(), 1u) << "the writer matched the revoked reader";
  EXPECT_EQ(view.matched(), 0u) << "the dashboards' copy matched the revoked reader";
}

// Issue 26: an identity whose certificate expires within 30 days is warned about at start, with
// the command that renews it; two years (the default) is not.
TEST(Security, AnExpiringCertificateIsWarnedWithTheCommandThatRenewsIt) {
  EXPECT_EQ(bus::expiry_warning(secure("plant")), "");
  const std::string ks = make_keystore("keystore-expiring", "PAM_KEYS_DAYS=10");
  const std::string w = bus::expiry_warning(secure_in(ks, "plant"));
  EXPECT_NE(w.find("expires in "), std::string::npos) << w;
  EXPECT_NE(w.find(" days; renew it"), std::string::npos) << w;
  EXPECT_NE(w.find("pamctl keys renew plant"), std::string::npos) << w;
  const std::string renew = std::string(PAM_KEYS_SCRIPT) + " renew plant --quiet --keystore " + ks;
  ASSERT_EQ(std::system(renew.c_str()), 0) << renew;
  EXPECT_EQ(bus::expiry_warning(secure_in(ks, "plant")), "") << "renewed for two years";
  EXPECT_NE(bus::expiry_warning(secure_in(ks, "controller")), "") << "renew NAME renews that one only";
}

// Issue 26: under systemd's LoadCredential= a service gets its own identity's files in
// $CREDENTIALS_DIRECTORY and takes them from there (the keystore stays root's); a folder without a
// key.pem is not an identity (the keystore is used); a credentials folder that lacks one is said.
TEST(Security, TheUnitsCredentialsFolderIsUsedWhenItHoldsAnIdentity) {
  const std::string creds = std::string(PAM_TEST_DATA_DIR) + "/credentials-test";
  fs::remove_all(creds);
  fs::create_directories(creds);
  const std::string id = keystore() + "/identities/plant/";
  ::setenv("CREDENTIALS_DIRECTORY", creds.c_str(), 1);
  EXPECT_FALSE(bus::security_files(secure("plant")).from_credentials) << "an empty folder taken for an identity";
  fs::copy_file(id + "key.pem", creds + "/key.pem");
  fs::copy_file(id + "cert.pem", creds + "/cert.pem");
  const std::string lacking = error_of(secure("plant"));
  EXPECT_NE(lacking.find("lack " + creds + "/ca.pem"), std::string::npos) << lacking;
  fs::copy_file(keystore() + "/ca/ca.pem", creds + "/ca.pem");
  fs::copy_file(keystore() + "/ca/crl.pem", creds + "/crl.pem");
  fs::copy_file(keystore() + "/governance.p7s", creds + "/governance.p7s");
  fs::copy_file(id + "permissions.p7s", creds + "/permissions.p7s");
  EXPECT_EQ(error_of(secure("plant")), "");
  eprosima::fastdds::dds::DomainParticipantQos q;
  bus::apply_security(secure("plant"), q);
  std::map<std::string, std::string> p;
  for (const auto& kv : q.properties().properties()) p[kv.name()] = kv.value();
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.private_key"], "file://" + creds + "/key.pem");
  EXPECT_EQ(p["dds.sec.access.builtin.Access-Permissions.governance"], "file://" + creds + "/governance.p7s");
  EXPECT_EQ(p["dds.sec.auth.builtin.PKI-DH.identity_crl"], "file://" + creds + "/crl.pem");
  // A participant made from them talks to one made from the keystore.
  {
    bus::DdsContext plant(options(secure("plant")), "test-plant-creds");
    ::unsetenv("CREDENTIALS_DIRECTORY");
    bus::DdsContext controller(options(secure("controller")), "test-controller");
    const std::string topic = bus::topic::plant_loop_state("sec-creds");
    auto w = plant.writer<msg::PlantStatePubSubType>(topic, "per_sample");
    auto r = controller.reader<msg::PlantStatePubSubType>(topic, "per_sample");
    EXPECT_TRUE(wait_matched(w, 15)) << "the plant from its credentials did not match the controller";
    // (each side sees the match when its own discovery does: the reader a moment after the writer,
    // seen 0 once beside other tests, 2026-12-25)
    EXPECT_TRUE(wait_matched(r, 15)) << "the controller did not match the plant from its credentials";
    EXPECT_EQ(r.matched(), 1u);
  }
  ::unsetenv("CREDENTIALS_DIRECTORY");
}
