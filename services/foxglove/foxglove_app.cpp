// pam-foxglove: a Foxglove WebSocket server (foxglove_bridge's protocol) for Foxglove, PlotJuggler
// and any client of @foxglove/ws-protocol: every dashboard-readable topic of the rigs it serves is a
// channel (foxglove_protocol.hpp); a topic is read from DDS, as the dashboard identity, only while a
// client subscribes to it, and each sample goes on as it came (its CDR bytes; no decimation). The
// DDS participant is made when the first client connects, so an idle server costs the run nothing.
// Read-only: no clientPublish, parameters or services.
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <set>
#include <thread>

#include "services/common/liveness.hpp"
#include "services/common/realtime.hpp"
#include "services/common/rigs.hpp"
#include "services/common/service_main.hpp"
#include "services/foxglove/foxglove_server.hpp"
#include "services/topic/topic_dds.hpp"
#include "util/version.hpp"

namespace pam::services {
namespace {

std::string g_rigs;
foxglove::ServerOptions g_ws;
std::size_t g_queue_kb = 8192;

// One DDS topic read for the channels that carry it (its omgidl and its ros2msg channel).
struct TopicRead {
  std::string dds_topic, type, profile;
  std::vector<std::uint32_t> channels;
  topic::RawReader reader;  // .reader null: not read now
};

std::vector<TopicRead> topics_of(const std::vector<foxglove::Channel>& channels) {
  std::vector<TopicRead> out;
  for (const auto& c : channels) {
    auto it = std::find_if(out.begin(), out.end(), [&](const TopicRead& t) { return t.dds_topic == c.dds_topic(); });
    if (it == out.end()) it = out.insert(out.end(), TopicRead{c.dds_topic(), c.dds_type, c.dds_profile, {}, {}});
    it->channels.push_back(c.id);
  }
  return out;
}

std::string new_session_id() {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  return std::to_string(ns) + "-" + std::to_string(::getpid());
}

int run_foxglove(const config::Experiment& e, const ServiceOptions& o) {
  const std::vector<config::Experiment> rigs = experiments_for_rigs(e, g_rigs);  // ConfigError: exit 2
  if (g_ws.port == 0) {
    spdlog::info("--ws-port 0 (or PAM_WS_PORT=0): no Foxglove server");
    return 0;
  }
  keep_off_realtime_cpus(e, "pam-foxglove");  // before any thread: Fast DDS's and Asio's inherit it
  std::vector<std::string> names;
  std::string list;
  for (const auto& r : rigs) {
    names.push_back(r.rig);
    list += (list.empty() ? "" : ",") + r.rig;
  }
  auto options = g_ws;
  options.queue_bytes = g_queue_kb * 1024;
  options.session_id = new_session_id();
  options.metadata = {{"rigs", list}, {"version", util::version_text("pam-foxglove")}};
  std::unique_ptr<foxglove::Server> server;
  try {
    server = std::make_unique<foxglove::Server>(foxglove::channels_for(names), options);
  } catch (const std::exception& x) {
    // Like the live page: the run matters more than this view of it (pamctl goes on without it).
    spdlog::warn("{}; no Foxglove server (another run has it? give --ws-port or PAM_WS_PORT)", x.what());
    return 0;
  }
  server->start();
  spdlog::info("foxglove on ws://{}:{} (rigs {}; {} channels; session {})", options.address, server->port(), list,
               server->channels().size(), options.session_id);
  std::vector<TopicRead> topics = topics_of(server->channels());
  std::unique_ptr<bus::DdsContext> ctx;
  std::unique_ptr<WakeOnStop> wake_on_stop;  // (destroyed before ctx)
  Liveness liveness(o.run_dir + "/foxglove.alive");
  liveness.ready();
  double last_log = util::monotonic_seconds();
  std::set<std::string> warned;  // clients whose drops were said as a warning
  while (!g_stop) {
    const auto wanted = server->wanted();
    if (!ctx && !wanted.empty()) {
      ctx = std::make_unique<bus::DdsContext>(o.dds, "pam-foxglove");
      wake_on_stop = std::make_unique<WakeOnStop>(*ctx);
      spdlog::info("a client subscribed: reading DDS domain {} as '{}'", o.dds.domain,
                   o.dds.security.enabled ? o.dds.security.identity : "unsecured");
    }
    if (ctx) {
      for (auto& t : topics) {
        const bool want = std::any_of(t.channels.begin(), t.channels.end(), [&](auto id) { return wanted.count(id); });
        if (want && !t.reader.reader) {
          topic::with_type(t.type,
                           [&](auto p) { t.reader = topic::raw_reader<decltype(p)>(*ctx, t.dds_topic, t.profile); });
          spdlog::info("reading {}", t.dds_topic);
        } else if (!want && t.reader.reader) {
          ctx->drop_reader(t.reader.reader);
          t.reader = {};
          spdlog::info("no longer reading {} (no client subscribes)", t.dds_topic);
        }
      }
      ctx->wait(0.05);
      for (auto& t : topics) {
        if (!t.reader.reader) continue;
        t.reader.drain([&](const std::uint8_t* data, std::size_t n, std::uint64_t ns) {
          for (const auto id : t.channels) server->publish(id, ns, data, n);
        });
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (util::monotonic_seconds() - last_log >= 1.0) {
      last_log = util::monotonic_seconds();
      // A warning the first time a client loses frames (pamctl run shows it), then a count a second in
      // the log only: a slow dashboard does not flood the run's terminal.
      for (const auto& [remote, n] : server->take_drops()) {
        if (warned.insert(remote).second)
          spdlog::warn(
              "client {}: {} frames dropped in the last second: its connection is slower than the run "
              "(queue over {} KiB); its drops are counted here from now on",
              remote, n, g_queue_kb);
        else
          spdlog::info("client {}: {} frames dropped in the last second", remote, n);
      }
    }
    liveness.beat();
  }
  const auto s = server->stats();
  server->stop();
  spdlog::info("stopped: {} frames sent, {} dropped, {} connections refused", s.sent, s.dropped, s.refused);
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  g_ws.port = env_port("PAM_WS_PORT", 8765, "pam-foxglove", "no server");
  if (g_ws.port < 0) return 2;
  return service_main(
      argc, argv, "pam-foxglove",
      "read-only Foxglove WebSocket server (Foxglove, PlotJuggler) of the rigs' dashboard topics",
      [](CLI::App& app) {
        app.add_option("--rigs", g_rigs, "serve several rigs: a,b,c (default: the experiment's rig)");
        app.add_option("--ws-port", g_ws.port, "WebSocket port (default $PAM_WS_PORT or 8765); 0 = no server")
            ->check(CLI::Range(0, 65535));
        app.add_option("--ws-address", g_ws.address, "address to listen on (a LAN address serves other hosts)")
            ->capture_default_str();
        app.add_option("--ws-origin", g_ws.origins,
                       "a web page origin allowed besides this host's and https://app.foxglove.dev (repeatable)");
        app.add_option("--ws-queue-kb", g_queue_kb, "per client: unsent KiB above which its frames are dropped")
            ->capture_default_str()
            ->check(CLI::Range(std::size_t{16}, std::size_t{1} << 20));
        app.add_option("--ws-clients", g_ws.max_clients, "at most this many clients at once (more are refused)")
            ->capture_default_str()
            ->check(CLI::Range(std::size_t{1}, std::size_t{256}));
      },
      run_foxglove, "dashboard");
}
