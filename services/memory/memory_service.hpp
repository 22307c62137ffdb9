// pam-memory's service loop, apart from DDS: takes the upload chunks and the requests that
// arrived, answers them with MemoryServer (open, load, commit), sends downloads in chunks, and
// publishes the store's status after every change and once a second. Requests are idempotent: a
// request seen again (the controller sends it again, soon and then every second, until its reply comes) gets the
// reply it got the first time, and a download is not served twice. Driven through a MemoryPort
// and the time given to poll(); pam-memory's app puts DDS behind the port (the domain's types here,
// services/common/wire.hpp maps them to the IDL's there).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "services/common/domain.hpp"
#include "services/common/health_sink.hpp"
#include "services/common/profile_assembly.hpp"
#include "services/memory/memory_server.hpp"

namespace pam::services {

class MemoryPort {
 public:
  virtual ~MemoryPort() = default;
  virtual void send(std::uint64_t request_id, const Reply& r) = 0;  // pam/<rig>/memory/reply
  virtual void send(const StoreView& s) = 0;                        // pam/<rig>/memory/status
  // pam/<rig>/memory/download. False when the writer cannot take it now (its history is full).
  virtual bool send(const Chunk& c) = 0;
  virtual bool take(MemoryRequestView& r) = 0;
  // Who sent the request take() gave last (the writer's identity on the bus): a controller's
  // session. Its repeated requests get the first answer again; another session's request with the
  // same id (ids start from the wall clock) is answered on its own (issue 26). 0: one session.
  virtual std::uint64_t request_source() const { return 0; }
  // pam/<rig>/memory/upload: the chunk's data stays valid until the next take.
  virtual bool take(Chunk& c) = 0;
  virtual void sleep(double seconds) = 0;
  virtual HealthSink& health() = 0;
};

class MemoryService {
 public:
  MemoryService(store::ProfileStore& store, const std::string& rig, std::string database, MemoryPort& port);
  // The status once, at start.
  void start(double now);
  // Everything that arrived since the last poll, then the status if a second has passed.
  void poll(double now);
  const MemoryServer& server() const noexcept { return server_; }

 private:
  void handle(const MemoryRequestView& req, std::uint64_t source);
  Reply answer(const MemoryRequestView& req);
  void reply(std::uint64_t request_id, const Reply& r);
  void publish_status();

  store::ProfileStore& store_;
  MemoryServer server_;
  std::string rig_, database_;
  MemoryPort& port_;
  std::uint64_t download_id_ = 0;
  std::uint32_t last_iteration_ = 0;
  double last_status_ = 0.0;
  std::vector<double> profile_;
  // The replies to the last kRemembered requests, by (session, request id).
  static constexpr std::size_t kRemembered = 64;
  using RequestKey = std::pair<std::uint64_t, std::uint64_t>;
  std::map<RequestKey, Reply> answered_;
  std::deque<RequestKey> answered_order_;

 public:
  std::uint64_t repeated_requests() const noexcept { return repeated_; }

 private:
  std::uint64_t repeated_ = 0;
  std::uint64_t quarantined_ = 0;
};

}  // namespace pam::services
