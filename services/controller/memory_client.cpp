#include "services/controller/memory_client.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "services/common/profile_assembly.hpp"
#include "services/common/wire_enums.hpp"
#include "util/fnv1a.hpp"
#include "util/resend.hpp"

namespace pam::services {

std::optional<Reply> MemoryClient::request(MemoryRequestView req, const std::string& what) {
  req.request_id = ids_.next();
  req.lineage_id = lineage_;
  util::Resend resend(0.05, 1.0);  // 0, 0.05, 0.15, 0.35, 0.75 s, then every second (util/resend.hpp)
  const double waiting_since = port_.now();
  bool warned = false;
  std::uint64_t id = 0;
  Reply r;
  while (!port_.stop_requested()) {
    if (resend.due(port_.now())) port_.send(req);
    if (!warned && port_.now() - waiting_since > 3.0) {
      port_.health().fault(0, "waiting for pam-memory to " + what);
      warned = true;
    }
    if (port_.now() - waiting_since > kReplyDeadline) {
      port_.health().fault(0, "pam-memory did not answer for " + std::to_string(static_cast<int>(kReplyDeadline)) +
                                  " s (" + what + "); giving up");
      return std::nullopt;
    }
    port_.wait(resend.wait_for(port_.now(), 0.1));
    while (port_.take(id, r))
      if (id == req.request_id) return r;
    port_.health().tick(0);
  }
  return std::nullopt;
}

std::optional<Lineage> MemoryClient::open(const std::string& law, const std::string& config_hash,
                                          const std::string& former_hash, std::uint32_t width, std::uint64_t samples) {
  MemoryRequestView open;
  open.kind = to_wire(MemoryRequestKind::Open);
  open.law = law;
  open.config_hash = config_hash;
  open.former_config_hash = former_hash;  // finds a lineage stored before the identity changed
  open.width = width;
  open.samples = samples;
  auto reply = request(open, "open the lineage");
  if (!reply) return std::nullopt;
  if (!reply->ok) {
    fatal_ = reply->fatal;
    throw std::runtime_error("memory refused the lineage: " + reply->error);
  }
  lineage_ = reply->lineage_id;
  return Lineage{reply->lineage_id, reply->iteration};
}

std::optional<LoadedProfile> MemoryClient::load_latest(std::size_t size, std::uint32_t committed) {
  for (int attempt = 1; !port_.stop_requested(); ++attempt) {
    MemoryRequestView req;
    req.kind = to_wire(MemoryRequestKind::LoadLatest);
    auto r = request(req, "load the latest profile");
    if (!r) return std::nullopt;
    if (!r->ok) {
      spdlog::error("memory cannot serve the latest profile: {}", r->error);
      return std::nullopt;
    }
    ProfileAssembler in;
    in.expect(r->transfer_id, size, r->lineage_id, r->iteration);
    const double start = port_.now();
    Chunk c;
    while (!in.complete() && !in.bad() && port_.now() - start < 10.0 && !port_.stop_requested()) {
      port_.wait(0.1);
      while (port_.take(c)) in.offer(c);
    }
    if (in.complete() && util::profile_checksum(in.data().data(), in.data().size()) == r->checksum) {
      spdlog::info("loaded iteration {} ({} values) from memory", r->iteration, in.data().size());
      if (r->iteration != committed)
        port_.health().fault(r->iteration, "memory served iteration " + std::to_string(r->iteration) + ", expected " +
                                               std::to_string(committed) +
                                               " (a damaged one was quarantined): going on from " +
                                               std::to_string(r->iteration));
      return LoadedProfile{r->iteration, std::move(in.data())};
    }
    port_.health().fault(0,
                         "download of the latest profile failed (attempt " + std::to_string(attempt) + "), retrying");
  }
  return std::nullopt;
}

bool MemoryClient::commit(std::uint32_t k, const std::vector<double>& profile) {
  const std::uint64_t checksum = util::profile_checksum(profile.data(), profile.size());
  const double t0 = port_.now();
  int failed_uploads = 0;
  for (int attempt = 1; !port_.stop_requested(); ++attempt) {
    const std::uint64_t transfer = ids_.next();
    // The commit request must not overtake the chunks: wait until memory has them all.
    const bool sent = send_profile([this](const Chunk& c) { return port_.send(c); }, [this] { port_.sleep(0.01); },
                                   lineage_, k, transfer, profile);
    if (!sent || !port_.upload_acknowledged(20.0)) {
      ++failed_uploads;
      // Every reliable reader of memory/upload must take the chunks: one that does not (a stuck
      // dashboard) stalls the upload, which the number of readers shows.
      const std::string why = "upload of iteration " + std::to_string(k) + " did not go out whole (" +
                              std::to_string(port_.upload_readers()) + " readers on memory/upload; 1 expected)";
      if (failed_uploads >= kUploadAttempts) {
        port_.health().fault(k, why + "; giving up after " + std::to_string(failed_uploads) + " attempts");
        return false;
      }
      port_.health().fault(k, why + "; retrying");
      port_.sleep(0.5);
      continue;
    }
    MemoryRequestView req;
    req.kind = to_wire(MemoryRequestKind::Commit);
    req.iteration = k;
    req.transfer_id = transfer;
    req.checksum = checksum;
    auto r = request(req, "commit iteration " + std::to_string(k));
    if (!r) return false;
    if (r->ok) {
      // What the upload costs (the chunks, encrypted for memory's identity: tests/README.md, "Security cost").
      spdlog::info("iteration {} committed: {:.1f} MB uploaded in {:.2f} s", k,
                   static_cast<double>(profile.size()) * sizeof(double) / 1e6, port_.now() - t0);
      return true;
    }
    if (r->fatal) {
      fatal_ = true;
      port_.health().fault(k, "commit of iteration " + std::to_string(k) + " refused for good: " + r->error);
      return false;
    }
    port_.health().fault(k, "commit of iteration " + std::to_string(k) + " refused: " + r->error + "; retrying");
    if (attempt >= 20) {
      spdlog::error("giving up on committing iteration {}", k);
      return false;
    }
  }
  return false;
}

}  // namespace pam::services
