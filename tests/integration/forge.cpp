// pam_forge: a test tool that forges the controller's next valve command and sends it to the plant
// as raw RTPS datagrams on 127.0.0.1, with everything a reader of valve/command learns (the
// recorder identity may read it; a dashboard no longer may): the controller's writer GUID, the next
// sequence number, the session, iteration and sample the plant waits for, and the command's layout.
// It is what an attacker who has seen the commands, with no certificate at all, can do without the
// controller's keys.
//   pam_forge --rig RIG --stop-pid PID --plant-pid PID [--identity none|NAME] [--keystore DIR]
// It reads valve/command and plant/state; once it has read 200 of each it stops the controller
// (SIGSTOP PID: the plant is then left waiting for one command in the middle of an iteration), waits
// until no command has come for 0.15 s, sends the forged command (sample K, the sequence next) to each
// UDP port the plant has open (/proc), watches plant/state for 1 s, resumes the controller
// (SIGCONT) and prints one line the test judges:
//   "accepted: forged command for sample K (sequence S) sent to N ports; the plant went on to sample K+1"
//   "not accepted: forged command for sample K (sequence S) sent to N ports; no plant state after sample K in 1 s"
// Exit 0 for either; 2 when it could not forge (nothing read, no stall inside an iteration).
// With security off the forgery is accepted (the test's control: the datagram is right). With DDS
// Security on, neither rtps nor metadata ENCRYPT_WITH_ORIGIN_AUTHENTICATION stopped it (each tried alone):
// Fast DDS 2.9.1 takes an RTPS message or submessage without protection as plain; the payload cipher
// (pam-keys) does: the plant's reader refuses a payload that is not encrypted ("Error decoding encoded payload").
#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/rtps/common/Types.h>

#include "bus/dds_context.hpp"
#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"
#include "support/attacker_identity.hpp"
#include "util/udp_sockets.hpp"

using namespace pam;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void put16(std::vector<std::uint8_t>& b, std::uint16_t v) {  // little endian (the E flag is set)
  b.push_back(static_cast<std::uint8_t>(v & 0xff));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
}

// One RTPS message (RTPS 2.3, section 8.3 and 9.4): the header with the controller's GUID prefix,
// INFO_TS and one DATA submessage from the controller's writer to any reader (ENTITYID_UNKNOWN).
std::vector<std::uint8_t> rtps_data(const rtps::GUID_t& writer, std::int64_t seq, const rtps::SerializedPayload_t& p) {
  std::vector<std::uint8_t> b = {'R', 'T', 'P', 'S', 2, 3, rtps::c_VendorId_eProsima[0], rtps::c_VendorId_eProsima[1]};
  b.insert(b.end(), writer.guidPrefix.value, writer.guidPrefix.value + 12);
  // INFO_TS (0x09), E: now.
  b.push_back(0x09);
  b.push_back(0x01);
  put16(b, 8);
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(now);
  put32(b, static_cast<std::uint32_t>(secs.count()));
  put32(b, static_cast<std::uint32_t>(std::chrono::duration<double>(now - secs).count() * 4294967296.0));
  // DATA (0x15), E | D; the payload padded to 4 octets.
  const std::uint32_t padded = (p.length + 3u) & ~3u;
  b.push_back(0x15);
  b.push_back(0x01 | 0x04);
  put16(b, static_cast<std::uint16_t>(20 + padded));
  put16(b, 0);   // extraFlags
  put16(b, 16);  // octetsToInlineQos: from after this field to the payload (no inline QoS)
  for (int i = 0; i < 4; ++i) b.push_back(0);  // readerId ENTITYID_UNKNOWN: every matched reader
  b.insert(b.end(), writer.entityId.value, writer.entityId.value + 4);
  put32(b, static_cast<std::uint32_t>(seq >> 32));  // writerSN: high, low
  put32(b, static_cast<std::uint32_t>(seq & 0xffffffff));
  b.insert(b.end(), p.data, p.data + p.length);
  b.resize(b.size() + (padded - p.length), 0);
  return b;
}

// The UDP ports process `pid` has open (common/util/udp_sockets.hpp), listed when the forged
// command is sent: a participant opens some of its sockets late.
std::vector<int> udp_ports_of(int pid) {
  std::vector<int> ports;
  if (const auto sockets = util::udp_sockets_of(std::to_string(pid)))
    for (const auto& s : *sockets) ports.push_back(s.port);
  return ports;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pam_forge: forges the controller's next valve command as raw RTPS (tests only)"};
  std::string rig;
  test::AttackerIdentity who;
  int stop_pid = 0, plant_pid = 0;
  double seconds = 30.0;
  app.add_option("--rig", rig, "rig name")->required();
  app.add_option("--stop-pid", stop_pid, "the controller's pid (SIGSTOP, then SIGCONT)")->required();
  app.add_option("--plant-pid", plant_pid, "the plant's pid (the forgery goes to each of its UDP ports on 127.0.0.1)")
      ->required();
  app.add_option("--seconds", seconds, "give up after this long")->check(CLI::Range(1.0, 120.0));
  who.add_to(app);
  CLI11_PARSE(app, argc, argv);
  const bus::DdsOptions o = who.dds();
  bool stopped = false;
  try {
    bus::DdsContext ctx(o, "pam_forge");
    namespace t = bus::topic;
    auto commands = ctx.reader<msg::ValveCommandPubSubType>(t::valve_command(rig), "per_sample");
    auto states = ctx.reader<msg::PlantStatePubSubType>(t::plant_state(rig), "per_sample");
    msg::ValveCommand cmd, last_cmd;
    msg::PlantState st, last_st;
    bus::fdds::SampleInfo info;
    rtps::GUID_t writer;
    std::int64_t last_seq = -1;
    std::size_t n_commands = 0, n_states = 0;
    auto drain = [&] {
      bool got = false;
      while (commands.get()->take_next_sample(&cmd, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        last_cmd = cmd;
        writer = info.sample_identity.writer_guid();
        last_seq = info.sample_identity.sequence_number().to64long();
        ++n_commands;
        got = true;
      }
      while (states.get()->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        last_st = st;
        ++n_states;
      }
      return got;
    };
    const auto start = Clock::now();
    while (n_commands < 200 || n_states < 200) {
      if (since(start) > seconds) {
        std::printf("could not forge: %zu commands and %zu states read in %.0f s (not a reader of both?)\n", n_commands,
                    n_states, seconds);
        return 2;
      }
      ctx.wait(0.001);
      drain();
    }
    if (kill(stop_pid, SIGSTOP) != 0) {
      std::printf("could not forge: SIGSTOP %d: %s\n", stop_pid, std::strerror(errno));
      return 2;
    }
    stopped = true;
    auto quiet_since = Clock::now();
    while (since(quiet_since) < 0.15) {
      ctx.wait(0.005);
      if (drain()) quiet_since = Clock::now();
    }
    // The controller may have been stopped between its datagram to the plant and the one to this
    // reader (a reliable writer sends each matched reader its own): the plant is then a sample or two
    // ahead of what was read here. One command per sample: the sequence goes up by one per sample.
    const std::uint64_t behind = last_st.sample() - last_cmd.sample();
    if (last_st.iteration() != last_cmd.iteration() || last_st.sample() <= last_cmd.sample() || behind > 3) {
      kill(stop_pid, SIGCONT);
      std::printf("could not forge: no stall inside an iteration (last state %u:%llu, last command %u:%llu)\n",
                  last_st.iteration(), static_cast<unsigned long long>(last_st.sample()), last_cmd.iteration(),
                  static_cast<unsigned long long>(last_cmd.sample()));
      return 2;
    }
    // The command the plant waits for, with the controller's last values.
    msg::ValveCommand forged = last_cmd;
    forged.sample(last_st.sample());
    msg::ValveCommandPubSubType type;
    rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&forged)());
    if (!type.serialize(&forged, &payload)) {
      kill(stop_pid, SIGCONT);
      std::printf("could not forge: the command did not serialise\n");
      return 2;
    }
    const std::int64_t seq = last_seq + static_cast<std::int64_t>(behind);
    const auto datagram = rtps_data(writer, seq, payload);
    const std::vector<int> ports = udp_ports_of(plant_pid);
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    int sent = 0;
    for (const int port : ports) {
      sockaddr_in to{};
      to.sin_family = AF_INET;
      to.sin_port = htons(static_cast<std::uint16_t>(port));
      to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only
      if (sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
          static_cast<ssize_t>(datagram.size()))
        ++sent;
    }
    close(fd);
    const std::uint64_t waited = last_st.sample();
    const auto sent_at = Clock::now();
    while (since(sent_at) < 1.0 && last_st.sample() == waited) {
      ctx.wait(0.005);
      drain();
    }
    kill(stop_pid, SIGCONT);
    stopped = false;
    const auto k = static_cast<unsigned long long>(waited);
    const auto s = static_cast<long long>(seq);
    if (last_st.sample() > waited && last_st.iteration() == forged.iteration())
      std::printf(
          "accepted: forged command for sample %llu (sequence %lld) sent to %d ports; the plant went on to "
          "sample %llu\n",
          k, s, sent, static_cast<unsigned long long>(last_st.sample()));
    else
      std::printf(
          "not accepted: forged command for sample %llu (sequence %lld) sent to %d ports; no plant state "
          "after sample %llu in 1 s\n",
          k, s, sent, k);
  } catch (const std::exception& e) {
    if (stopped) kill(stop_pid, SIGCONT);
    std::fprintf(stderr, "pam_forge: %s\n", e.what());
    return 1;
  }
  return 0;
}
