// Round trip between two processes, the plant -> controller -> plant pattern of lockstep: a
// PlantState out, a ValveCommand back, over the project's DDS profile (shared memory, and UDP on
// loopback only) and, as the floor this machine allows, over a pair of pipes. Prints median,
// p99, p99.9 and max in microseconds. With DDS Security (the plant's and the controller's
// identities of $PAM_KEYSTORE; tests/bench/security_cost.sh makes one) as well, when asked:
//   build/tests/bench/pam_roundtrip_bench [round_trips] [udp|listener|udp-secure|listener-secure|shm|pipe]
// (pipe: the pipe ping-pong alone, as tests/bench/realtime_bench.sh runs it on the loop's CPU and priority)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "bus/dds_context.hpp"
#include "bus/session_key_cache.hpp"
#include "bus/topics.hpp"
#include "pam_plantPubSubTypes.h"

using namespace pam;
using Clock = std::chrono::steady_clock;
using fdds_listener = eprosima::fastdds::dds::DataReaderListener;

namespace {

bool g_secure = false;  // modes *-secure: both sides with their DDS Security identity

bus::DdsOptions options(int domain, const char* identity) {
  bus::DdsOptions o;
  o.domain = domain;
  if (g_secure) {
    o.security = bus::tool_security(identity);
    o.security.enabled = true;
    o.security.identity = identity;
  }
  return o;
}

void report(const char* name, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[static_cast<std::size_t>(p * static_cast<double>(us.size() - 1))]; };
  std::printf("%-34s n=%-6zu median %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  (%.0f round trips/s)\n", name,
              us.size(), q(0.5), q(0.99), q(0.999), us.back(), 1e6 / q(0.5));
  std::fflush(stdout);
}

std::vector<double> pipe_pingpong(int n) {
  int up[2], down[2];
  if (pipe(up) != 0 || pipe(down) != 0) std::exit(1);
  const pid_t child = fork();
  if (child == 0) {
    char b[48];
    for (int i = 0; i < n + 100; ++i) {
      if (read(up[0], b, sizeof b) != sizeof b) _exit(1);
      if (write(down[1], b, sizeof b) != sizeof b) _exit(1);
    }
    _exit(0);
  }
  std::vector<double> us;
  char b[48] = {};
  for (int i = 0; i < n + 100; ++i) {
    const auto t0 = Clock::now();
    if (write(up[1], b, sizeof b) != sizeof b || read(down[0], b, sizeof b) != sizeof b) std::exit(1);
    if (i >= 100) us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  waitpid(child, nullptr, 0);
  return us;
}

std::vector<double> dds_pingpong(int n, bus::Transport transport, int domain) {
  // the topics the controller reads and writes (bus/topics.hpp), of the rig "bench"
  const std::string ping = bus::topic::plant_loop_state("bench"), pong = bus::topic::valve_command("bench");
  const pid_t child = fork();
  if (child == 0) {  // the controller side: answers every state with a command
    bus::DdsContext ctx(options(domain, "controller"), "bench-echo");
    auto r = ctx.reader<msg::PlantStatePubSubType>(ping, "per_sample", transport);
    auto w = ctx.writer<msg::ValveCommandPubSubType>(pong, "per_sample");
    msg::PlantState s;
    msg::ValveCommand c;
    int answered = 0;
    const auto start = Clock::now();
    while (answered < n + 100 && Clock::now() - start < std::chrono::seconds(120)) {
      ctx.wait(0.5);
      while (r.take(s)) {
        c.sample(s.sample());
        w.write(c);
        ++answered;
      }
    }
    _exit(0);
  }
  bus::DdsContext ctx(options(domain, "plant"), "bench-plant");
  auto w = ctx.writer<msg::PlantStatePubSubType>(ping, "per_sample");
  auto r = ctx.reader<msg::ValveCommandPubSubType>(pong, "per_sample", transport);
  const auto match_deadline = Clock::now() + std::chrono::seconds(10);
  while ((w.matched() == 0 || r.matched() == 0) && Clock::now() < match_deadline) ctx.wait(0.05);
  std::vector<double> us;
  msg::PlantState s;
  msg::ValveCommand c;
  for (int i = 0; i < n + 100; ++i) {
    s.sample(static_cast<unsigned long long>(i));
    const auto t0 = Clock::now();
    w.write(s);
    bool got = false;
    while (!got) {
      ctx.wait(1.0);
      while (r.take(c)) got = got || c.sample() == static_cast<unsigned long long>(i);
      if (Clock::now() - t0 > std::chrono::seconds(5)) break;
    }
    if (!got) {
      std::printf("lost round trip %d; stopping\n", i);
      break;
    }
    if (i >= 100) us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  waitpid(child, nullptr, 0);
  return us;
}

// The same round trip with both sides answering inside the reader's listener, on Fast DDS's
// receive thread: one thread wake-up per hop instead of two (receive thread, then the WaitSet).
struct Echo : fdds_listener {
  bus::Writer<msg::ValveCommand>* w = nullptr;
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    msg::PlantState s;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      msg::ValveCommand c;
      c.sample(s.sample());
      w->write(c);
    }
  }
};

struct Ping : fdds_listener {
  bus::Writer<msg::PlantState>* w = nullptr;
  int n = 0, i = 0;
  Clock::time_point t0;
  std::vector<double> us;
  std::atomic<bool> done{false};
  void send() {
    msg::PlantState s;
    s.sample(static_cast<unsigned long long>(i));
    t0 = Clock::now();
    w->write(s);
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    msg::ValveCommand c;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || c.sample() != static_cast<unsigned long long>(i)) continue;
      if (i >= 100) us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      if (++i < n + 100)
        send();
      else
        done = true;
    }
  }
};

std::vector<double> dds_listener_pingpong(int n, int domain) {
  // the topics the controller reads and writes (bus/topics.hpp), of the rig "bench"
  const std::string ping = bus::topic::plant_loop_state("bench"), pong = bus::topic::valve_command("bench");
  const pid_t child = fork();
  if (child == 0) {
    bus::DdsContext ctx(options(domain, "controller"), "bench-echo");
    auto w = ctx.writer<msg::ValveCommandPubSubType>(pong, "per_sample");
    auto r = ctx.reader<msg::PlantStatePubSubType>(ping, "per_sample", bus::Transport::OwnPort);
    Echo echo;
    echo.w = &w;
    r.get()->set_listener(&echo);
    std::this_thread::sleep_for(std::chrono::seconds(1) * (5 + n / 2000));
    r.get()->set_listener(nullptr);
    _exit(0);
  }
  bus::DdsContext ctx(options(domain, "plant"), "bench-plant");
  auto w = ctx.writer<msg::PlantStatePubSubType>(ping, "per_sample");
  auto r = ctx.reader<msg::ValveCommandPubSubType>(pong, "per_sample", bus::Transport::OwnPort);
  const auto match_deadline = Clock::now() + std::chrono::seconds(10);
  while ((w.matched() == 0 || r.matched() == 0) && Clock::now() < match_deadline) ctx.wait(0.05);
  Ping p;
  p.w = &w;
  p.n = n;
  r.get()->set_listener(&p);
  p.send();
  const auto start = Clock::now();
  while (!p.done && Clock::now() - start < std::chrono::seconds(4 + n / 2000))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  r.get()->set_listener(nullptr);
  waitpid(child, nullptr, 0);
  return p.us;
}

}  // namespace

// Fast DDS must not be running in a process that forks, so each DDS measurement runs in a fresh
// process of this program: `pam_roundtrip_bench N shm|udp`.
int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(100, std::atoi(argv[1])) : 20000;
  const int domain = bus::default_domain() == 0 ? 90 : bus::default_domain();
  if (argc > 2) {
    const std::string mode = argv[2];
    if (mode == "pipe") {
      report("pipe ping-pong (the floor)", pipe_pingpong(n));
      return 0;
    }
    if (mode == "shm")
      report("DDS, the profile's transports (UDP since pam_loopback dropped SHM)",
             dds_pingpong(n, bus::Transport::Profile, domain));
    if (mode == "udp") report("DDS, UDP on 127.0.0.1 (default)", dds_pingpong(n, bus::Transport::OwnPort, domain));
    if (mode == "listener") report("DDS, UDP, answered in the listener", dds_listener_pingpong(n, domain));
    g_secure = true;
    if (mode == "udp-secure")
      report("DDS Security, UDP on 127.0.0.1", dds_pingpong(n, bus::Transport::OwnPort, domain));
    if (mode == "listener-secure") report("DDS Security, UDP, in the listener", dds_listener_pingpong(n, domain));
    if (mode == "udp-secure" || mode == "listener-secure") {  // this side's (the plant's) session key derivations
                                                              // (common/bus/session_key_cache.hpp)
      const bus::SessionKeyMemoStats k = bus::session_key_memo_stats();
      std::printf("%-34s %llu derived, %llu remembered (PAM_DDS_SESSION_KEY_MEMO=%s)\n", "  session keys, this side",
                  static_cast<unsigned long long>(k.misses), static_cast<unsigned long long>(k.hits),
                  std::getenv("PAM_DDS_SESSION_KEY_MEMO") ? std::getenv("PAM_DDS_SESSION_KEY_MEMO") : "1");
    }
    return 0;
  }
  std::printf("round trips between two processes, %d each, after 100 warm-up\n", n);
  report("pipe ping-pong (the floor)", pipe_pingpong(n));
  for (const char* mode : {"shm", "udp", "listener"}) {
    const std::string cmd = std::string(argv[0]) + " " + std::to_string(n) + " " + mode;
    if (std::system(cmd.c_str()) != 0) std::printf("%s measurement failed\n", mode);
  }
  report("pipe ping-pong (again)", pipe_pingpong(n));
  return 0;
}
