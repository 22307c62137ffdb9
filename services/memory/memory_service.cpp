#include "services/memory/memory_service.hpp"

#include <spdlog/spdlog.h>

#include "services/common/wire_enums.hpp"

namespace pam::services {

MemoryService::MemoryService(store::ProfileStore& store, const std::string& rig, std::string database, MemoryPort& port)
    : store_(store), server_(store, rig), rig_(rig), database_(std::move(database)), port_(port) {}

void MemoryService::start(double now) {
  publish_status();
  last_status_ = now;
}

void MemoryService::poll(double now) {
  Chunk chunk;
  while (port_.take(chunk))
    if (!server_.chunk(chunk)) spdlog::warn("rejected chunk {} of transfer {}", chunk.chunk, chunk.transfer_id);
  MemoryRequestView req;
  while (port_.take(req)) handle(req, port_.request_source());
  if (now - last_status_ > 1.0) {
    publish_status();
    last_status_ = now;
  }
  port_.health().tick(last_iteration_);
}

void MemoryService::handle(const MemoryRequestView& req, std::uint64_t source) {
  const RequestKey key{source, req.request_id};
  if (const auto seen = answered_.find(key); seen != answered_.end()) {
    ++repeated_;
    reply(req.request_id, seen->second);  // the same answer; a download is not sent again
    return;
  }
  const Reply r = answer(req);
  for (const auto& q : server_.take_quarantined()) {
    ++quarantined_;
    port_.health().fault(q.iteration, q.reason + ": quarantined (pam-memory list shows it); lineage " +
                                          std::to_string(q.lineage_id) + " goes on from its last good iteration");
  }
  answered_[key] = r;
  answered_order_.push_back(key);
  if (answered_order_.size() > kRemembered) {
    answered_.erase(answered_order_.front());
    answered_order_.pop_front();
  }
}

Reply MemoryService::answer(const MemoryRequestView& req) {
  switch (req.kind) {
    case to_wire(MemoryRequestKind::Open): {
      const Reply r = server_.open(req.law, req.config_hash, req.width, req.samples, req.former_config_hash);
      if (r.ok && server_.last_open_migrated()) {
        if (!server_.last_open_former_rig().empty())
          spdlog::info("lineage {}: found under the rig's former name '{}', continued as '{}'", r.lineage_id,
                       server_.last_open_former_rig(), rig_);
        else
          spdlog::info("lineage {}: found under its former config hash {}, continued as {}", r.lineage_id,
                       req.former_config_hash, req.config_hash);
      }
      if (r.ok)
        spdlog::info("lineage {} ({}/{}/{}): latest committed iteration {}", r.lineage_id, rig_, req.law,
                     req.config_hash, r.iteration);
      reply(req.request_id, r);
      publish_status();
      return r;
    }
    case to_wire(MemoryRequestKind::Load):
    case to_wire(MemoryRequestKind::LoadLatest): {
      Reply r =
          server_.load(req.lineage_id, req.kind == to_wire(MemoryRequestKind::Load) ? req.iteration : 0, profile_);
      r.transfer_id = ++download_id_;
      reply(req.request_id, r);
      if (r.ok && !send_profile([this](const Chunk& c) { return port_.send(c); }, [this] { port_.sleep(0.01); },
                                r.lineage_id, r.iteration, r.transfer_id, profile_))
        spdlog::warn("download {} of iteration {} did not go out whole", r.transfer_id, r.iteration);
      return r;
    }
    case to_wire(MemoryRequestKind::Commit): {
      const Reply r = server_.commit(req.lineage_id, req.iteration, req.transfer_id, req.checksum);
      if (r.ok)
        port_.health().event(r.iteration, "committed iteration " + std::to_string(r.iteration) + " of lineage " +
                                              std::to_string(r.lineage_id));
      reply(req.request_id, r);
      publish_status();
      return r;
    }
    default: {
      Reply r;
      r.error = "memory: unknown request kind " + std::to_string(req.kind);
      reply(req.request_id, r);
      return r;
    }
  }
}

void MemoryService::reply(std::uint64_t request_id, const Reply& r) {
  port_.send(request_id, r);
  if (!r.ok) spdlog::warn("request {}: {}", request_id, r.error);
}

void MemoryService::publish_status() {
  StoreView s;
  s.database = database_;
  const auto lineages = store_.lineages();
  s.lineages = static_cast<std::uint32_t>(lineages.size());
  s.lineage_id = server_.last_lineage();
  for (const auto& l : lineages) {
    if (static_cast<std::uint64_t>(l.id) != server_.last_lineage()) continue;
    s.latest_iteration = l.latest_iteration;
    last_iteration_ = l.latest_iteration;
    for (const auto& it : store_.iterations(l.id))
      if (it.iteration == l.latest_iteration) {
        s.latest_checksum = it.checksum;
        s.latest_bytes = it.bytes;
      }
  }
  s.commits = server_.commits();
  s.rejected_chunks = server_.rejected_chunks();
  s.quarantined = static_cast<std::uint32_t>(store_.quarantined().size());
  port_.send(s);
}

}  // namespace pam::services
