// pam-memory: the learned-parameter store. Reads pam/<rig>/memory/request and
// pam/<rig>/memory/upload; writes pam/<rig>/memory/reply, pam/<rig>/memory/download,
// pam/<rig>/memory/status (latched: what it holds) and pam/<rig>/health.
// Without DDS, on the database file alone:
//   pam-memory list|export|delete|verify --database FILE [--lineage ID] [--iteration K] [--out FILE]
// The loop is MemoryService's, the tools are store_tool's; this file only puts DDS behind them.
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "bus/topics.hpp"
#include "pam_memoryPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/realtime.hpp"
#include "services/common/rigs.hpp"
#include "services/common/service_main.hpp"
#include "services/common/wire.hpp"
#include "services/memory/memory_service.hpp"
#include "services/memory/store_tool.hpp"
#include "util/clock.hpp"

namespace pam::services {
namespace {

std::string g_database = "runs/memory.sqlite";

class DdsMemoryPort final : public MemoryPort {
 public:
  DdsMemoryPort(bus::DdsContext& ctx, const std::string& rig, const std::string& run_dir)
      : request_r_(ctx.reader<msg::MemoryRequestPubSubType>(bus::topic::memory_request(), rig)),
        reply_w_(ctx.writer<msg::MemoryReplyPubSubType>(bus::topic::memory_reply(), rig)),
        upload_r_(ctx.reader<msg::ProfileChunkPubSubType>(bus::topic::memory_upload(), rig, bus::Transport::OwnPort)),
        download_w_(ctx.writer<msg::ProfileChunkPubSubType>(bus::topic::memory_download(), rig)),
        status_w_(ctx.writer<msg::StoreStatusPubSubType>(bus::topic::memory_status(), rig)),
        health_(ctx, rig, "memory", run_dir) {}
  void send(std::uint64_t request_id, const Reply& r) override { reply_w_.write(wire::to_wire(request_id, r)); }
  void send(const StoreView& s) override { status_w_.write(wire::to_wire(s)); }
  bool send(const Chunk& c) override {
    wire::to_wire(c, download_);
    return download_w_.write(download_);
  }
  bool take(MemoryRequestView& r) override {
    if (!request_r_.take(request_, &source_)) return false;
    r = wire::from_wire(request_);
    return true;
  }
  std::uint64_t request_source() const override { return source_; }
  bool take(Chunk& c) override {
    if (!upload_r_.take(upload_)) return false;
    c = wire::view(upload_);
    return true;
  }
  void sleep(double seconds) override { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }
  HealthSink& health() override { return health_; }
  void ready() { health_.ready(); }

 private:
  bus::Reader<msg::MemoryRequest> request_r_;
  bus::Writer<msg::MemoryReply> reply_w_;
  bus::Reader<msg::ProfileChunk> upload_r_;
  bus::Writer<msg::ProfileChunk> download_w_;
  bus::Writer<msg::StoreStatus> status_w_;
  HealthPublisher health_;
  std::uint64_t source_ = 0;  // the writer of the last request taken
  // Kept messages (a ProfileChunk holds 32 KiB): the upload taken last (its chunk's data points
  // into it until the next take), the download being written, the request taken last.
  msg::ProfileChunk upload_, download_;
  msg::MemoryRequest request_;
};

std::string g_rigs;  // --rigs a,b,c: one store for several rigs

int run_memory(const config::Experiment& e, const ServiceOptions& o) {
  const std::vector<config::Experiment> rigs = experiments_for_rigs(e, g_rigs);  // ConfigError: exit 2
  keep_off_realtime_cpus(e, "pam-memory");  // before any thread (the store's, Fast DDS's) inherits it
  store::ProfileStore store(g_database);
  try {
    store.check_encodings();
  } catch (const store::NewerEncoding& err) {  // not damage: nothing quarantined, not restarted
    spdlog::error("{}", err.what());
    return 2;
  }
  store.set_retention(retention_of(e));  // applied after each commit
  bus::DdsContext ctx(o.dds, "pam-memory");
  WakeOnStop wake_on_stop(ctx);
  // One port and one service per rig, all on the one store: each rig's lineages are its own.
  std::vector<std::unique_ptr<DdsMemoryPort>> ports;
  std::vector<std::unique_ptr<MemoryService>> services;
  for (const auto& r : rigs) {
    ports.push_back(std::make_unique<DdsMemoryPort>(ctx, r.rig, o.run_dir));
    services.push_back(std::make_unique<MemoryService>(store, r.rig, g_database, *ports.back()));
  }
  std::string names;
  for (const auto& r : rigs) names += (names.empty() ? "'" : ", '") + r.rig + "'";
  spdlog::info(
      "rig{} {}, database {} ({} lineages); keeps the {} latest iterations{}{}", rigs.size() > 1 ? "s" : "", names,
      g_database, store.lineages().size(), e.retention.keep_latest,
      e.retention.keep_every ? fmt::format(", every {}th", e.retention.keep_every) : std::string(),
      e.retention.max_mb ? fmt::format(", others up to {} MB", e.retention.max_mb) : std::string(", all others"));
  for (auto& s : services) s->start(util::monotonic_seconds());
  for (auto& p : ports) p->ready();
  while (!g_stop) {
    ctx.wait(0.2);
    for (auto& s : services) s->poll(util::monotonic_seconds());
  }
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  // The store tools need no DDS and no experiment.
  if (argc > 1 && is_store_tool_command(argv[1])) {
    StoreToolArgs a;
    a.command = argv[1];
    a.database = g_database;
    CLI::App app{"pam-memory " + a.command + ": on the database file, no DDS"};
    app.add_option("--database", a.database, "SQLite file")->capture_default_str();
    app.add_option("--lineage", a.lineage, "lineage id (pam-memory list)");
    app.add_option("--iteration", a.iteration, "export: iteration (default: latest); restore: the quarantined one");
    app.add_option("--out", a.out, "export: CSV file");
    try {
      app.parse(argc - 1, argv + 1);
      return run_store_tool(a, std::cout, std::cerr);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : 2;
    } catch (const std::exception& e) {
      std::cerr << "pam-memory: " << e.what() << "\n";
      return 1;
    }
  }
  return service_main(
      argc, argv, "pam-memory",
      "the learned-parameter store (SQLite) on DDS; also: list | export | delete | verify | restore",
      [](CLI::App& app) {
        app.add_option("--database", g_database, "SQLite file")->capture_default_str();
        app.add_option("--rigs", g_rigs,
                       "serve several rigs from this one store: a,b,c (each with the experiment's settings under "
                       "its name); default: the experiment's rig");
      },
      run_memory);
}
