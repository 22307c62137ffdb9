// pam-memory: the learned-parameter store. Reads pam/<rig>/memory/request and
// pam/<rig>/memory/upload; writes pam/<rig>/memory/reply, pam/<rig>/memory/download,
// pam/<rig>/memory/status (latched: what it holds) and pam/<rig>/health.
// Without DDS, on the database file alone:
//   pam-memory list|export|delete --database FILE [--lineage ID] [--iteration K] [--out FILE]
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "dds/topics.hpp"
#include "math/profile_layout.hpp"
#include "pam_memoryPubSubTypes.h"
#include "services/common/health.hpp"
#include "services/common/profile_transfer.hpp"
#include "services/common/service_main.hpp"
#include "services/memory/memory_server.hpp"

namespace pam::services {
namespace {

std::string g_database = "runs/memory.sqlite";

int run_memory(const config::Experiment& e, const ServiceOptions& o) {
  store::ProfileStore store(g_database);
  MemoryServer server(store, e.rig);
  bus::DdsContext ctx(o.dds, "pam-memory");
  auto request_r = ctx.reader<msg::MemoryRequestPubSubType>(bus::topic::memory_request(e.rig), "request");
  auto reply_w = ctx.writer<msg::MemoryReplyPubSubType>(bus::topic::memory_reply(e.rig), "request");
  auto upload_r = ctx.reader<msg::ProfileChunkPubSubType>(bus::topic::memory_upload(e.rig), "chunks",
                                                          bus::Transport::UdpLoopback);
  auto download_w = ctx.writer<msg::ProfileChunkPubSubType>(bus::topic::memory_download(e.rig), "chunks");
  auto status_w = ctx.writer<msg::StoreStatusPubSubType>(bus::topic::memory_status(e.rig), "latched");
  HealthPublisher health(ctx, e.rig, "memory");
  spdlog::info("rig '{}', database {} ({} lineages)", e.rig, g_database, store.lineages().size());

  std::uint64_t download_id = 0;
  std::uint32_t last_iteration = 0;
  auto publish_status = [&] {
    msg::StoreStatus s;
    s.database(g_database.substr(0, 255));
    const auto lineages = store.lineages();
    s.lineages(static_cast<std::uint32_t>(lineages.size()));
    s.lineage_id(server.last_lineage());
    for (const auto& l : lineages) {
      if (static_cast<std::uint64_t>(l.id) != server.last_lineage()) continue;
      s.latest_iteration(l.latest_iteration);
      last_iteration = l.latest_iteration;
      for (const auto& it : store.iterations(l.id))
        if (it.iteration == l.latest_iteration) {
          s.latest_checksum(it.checksum);
          s.latest_bytes(it.bytes);
        }
    }
    s.commits(server.commits());
    s.rejected_chunks(server.rejected_chunks());
    status_w.write(s);
  };
  auto send_reply = [&](std::uint64_t request_id, const Reply& r) {
    msg::MemoryReply m;
    m.request_id(request_id);
    m.ok(r.ok);
    m.error(r.error.substr(0, 255));
    m.lineage_id(r.lineage_id);
    m.iteration(r.iteration);
    m.transfer_id(r.transfer_id);
    m.checksum(r.checksum);
    reply_w.write(m);
    if (!r.ok) spdlog::warn("request {}: {}", request_id, r.error);
  };

  publish_status();
  auto last_status = std::chrono::steady_clock::now();
  msg::MemoryRequest req;
  msg::ProfileChunk chunk;
  std::vector<double> profile;
  while (!g_stop) {
    ctx.wait(0.2);
    while (upload_r.take(chunk)) {
      Chunk c{chunk.lineage_id(), chunk.iteration(), chunk.transfer_id(), chunk.chunk(), chunk.chunks(),
              chunk.count(), chunk.offset(), chunk.checksum(), chunk.data().data(), msg::CHUNK_DOUBLES};
      if (!server.chunk(c)) spdlog::warn("rejected chunk {} of transfer {}", chunk.chunk(), chunk.transfer_id());
    }
    while (request_r.take(req)) {
      switch (req.kind()) {
        case msg::MEM_OPEN: {
          const Reply r = server.open(req.law().to_string(), req.config_hash().to_string(), req.width(), req.samples(),
                                      req.former_config_hash().to_string());
          if (r.ok && server.last_open_migrated())
            spdlog::info("lineage {}: found under its former config hash {}, continued as {}", r.lineage_id,
                         req.former_config_hash().to_string(), req.config_hash().to_string());
          if (r.ok) spdlog::info("lineage {} ({}/{}/{}): latest committed iteration {}", r.lineage_id, e.rig, req.law().to_string(),
                                 req.config_hash().to_string(), r.iteration);
          send_reply(req.request_id(), r);
          publish_status();
          break;
        }
        case msg::MEM_LOAD:
        case msg::MEM_LOAD_LATEST: {
          Reply r = server.load(req.lineage_id(), req.kind() == msg::MEM_LOAD ? req.iteration() : 0, profile);
          r.transfer_id = ++download_id;
          send_reply(req.request_id(), r);
          if (r.ok && !send_profile(download_w, r.lineage_id, r.iteration, r.transfer_id, profile))
            spdlog::warn("download {} of iteration {} did not go out whole", r.transfer_id, r.iteration);
          break;
        }
        case msg::MEM_COMMIT: {
          const Reply r = server.commit(req.lineage_id(), req.iteration(), req.transfer_id(), req.checksum());
          if (r.ok) health.event(r.iteration, "committed iteration " + std::to_string(r.iteration) + " of lineage " +
                                                  std::to_string(r.lineage_id));
          send_reply(req.request_id(), r);
          publish_status();
          break;
        }
        default: {
          Reply r;
          r.error = "memory: unknown request kind " + std::to_string(req.kind());
          send_reply(req.request_id(), r);
        }
      }
    }
    if (std::chrono::steady_clock::now() - last_status > std::chrono::seconds(1)) {
      publish_status();
      last_status = std::chrono::steady_clock::now();
    }
    health.tick(last_iteration);
  }
  return 0;
}

// list / export / delete, straight on the database file.
int run_tool(const std::string& command, std::int64_t lineage, std::uint32_t iteration, const std::string& out) {
  store::ProfileStore store(g_database);
  if (command == "list") {
    std::printf("%4s  %-12s %-14s %-16s %6s %8s %10s  %s\n", "id", "rig", "law", "config_hash", "width", "samples",
                "iterations", "created");
    for (const auto& l : store.lineages())
      std::printf("%4lld  %-12s %-14s %-16s %6u %8llu %10u  %s\n", static_cast<long long>(l.id), l.key.rig.c_str(),
                  l.key.law.c_str(), l.key.config_hash.c_str(), l.width, static_cast<unsigned long long>(l.samples),
                  l.iterations, l.created_at.c_str());
    if (lineage > 0) {
      for (const auto& it : store.iterations(lineage))
        std::printf("  iteration %4u  %10llu bytes  checksum %016llx  %s\n", it.iteration,
                    static_cast<unsigned long long>(it.bytes), static_cast<unsigned long long>(it.checksum),
                    it.committed_at.c_str());
    }
    return 0;
  }
  if (lineage <= 0) {
    std::cerr << "pam-memory " << command << ": --lineage ID is required (see pam-memory list)\n";
    return 2;
  }
  if (command == "delete") {
    if (!store.delete_lineage(lineage)) {
      std::cerr << "pam-memory delete: no lineage " << lineage << "\n";
      return 1;
    }
    std::cout << "deleted lineage " << lineage << "\n";
    return 0;
  }
  // export
  std::uint32_t k = iteration;
  if (k == 0) {
    const auto its = store.iterations(lineage);
    if (its.empty()) {
      std::cerr << "pam-memory export: lineage " << lineage << " has no committed iteration\n";
      return 1;
    }
    k = its.back().iteration;
  }
  const std::string path = out.empty() ? "lineage_" + std::to_string(lineage) + "_iteration_" + std::to_string(k) + ".csv" : out;
  // Columns named by the law's profile layout (w0.., theta0.., rho, varrho; u_ff), p0.. otherwise.
  std::vector<std::string> columns;
  if (const auto l = store.lineage_by_id(lineage))
    if (const auto layout = math::layout_for(l->key.law, static_cast<int>(l->width))) columns = layout->columns;
  store.export_csv(lineage, k, path, columns);
  std::cout << "wrote " << path << (columns.empty() ? " (columns p0..: not a layout of this project's laws)" : "")
            << "\n";
  return 0;
}

}  // namespace
}  // namespace pam::services

int main(int argc, char** argv) {
  using namespace pam::services;
  // The store tools need no DDS and no experiment.
  if (argc > 1 && (std::string(argv[1]) == "list" || std::string(argv[1]) == "export" || std::string(argv[1]) == "delete")) {
    CLI::App app{"pam-memory " + std::string(argv[1]) + ": on the database file, no DDS"};
    std::int64_t lineage = 0;
    std::uint32_t iteration = 0;
    std::string out;
    app.add_option("--database", g_database, "SQLite file")->capture_default_str();
    app.add_option("--lineage", lineage, "lineage id (pam-memory list)");
    app.add_option("--iteration", iteration, "export: iteration (default: latest)");
    app.add_option("--out", out, "export: CSV file");
    try {
      app.parse(argc - 1, argv + 1);
      return run_tool(argv[1], lineage, iteration, out);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : 2;
    } catch (const std::exception& e) {
      std::cerr << "pam-memory: " << e.what() << "\n";
      return 1;
    }
  }
  return service_main(
      argc, argv, "pam-memory", "the learned-parameter store (SQLite) on DDS; also: list | export | delete",
      [](CLI::App& app) { app.add_option("--database", g_database, "SQLite file")->capture_default_str(); },
      run_memory);
}
