// pam-controller's side of pam-memory's protocol, apart from DDS: open the lineage, load the
// latest committed profile (downloaded in chunks, re-assembled and checked), upload and commit an
// iteration. Requests are sent again until their reply comes: after 0.05, 0.1, 0.2, 0.4 s, then every second
// (util/resend.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "services/controller/controller_port.hpp"

namespace pam::services {

// Request ids unique across restarts: the app starts them at the start time in microseconds.
class RequestIds {
 public:
  explicit RequestIds(std::uint64_t start) : last_(start) {}
  std::uint64_t next() { return ++last_; }

 private:
  std::uint64_t last_;
};

struct Lineage {
  std::uint64_t id = 0;
  std::uint32_t committed = 0;  // its latest committed iteration
};

struct LoadedProfile {
  std::uint32_t iteration = 0;  // the one memory served: the latest good one
  std::vector<double> data;
};

class MemoryClient {
 public:
  // A request unanswered this long (sent again, then every second) is a final error: the caller exits
  // and its supervisor restarts it.
  static constexpr double kReplyDeadline = 60.0;
  // An upload that does not go out whole this many times running is a final error.
  static constexpr int kUploadAttempts = 10;

  MemoryClient(ControllerPort& port, RequestIds& ids) : port_(port), ids_(ids) {}

  // Opens (or creates) the lineage. Nothing when stopped; throws std::runtime_error with memory's
  // words when it refuses.
  std::optional<Lineage> open(const std::string& law, const std::string& config_hash, const std::string& former_hash,
                              std::uint32_t width, std::uint64_t samples);
  // The latest committed profile of `size` doubles, downloaded until it arrives whole and matches
  // its checksum. Nothing when stopped or when memory cannot serve it (logged). Memory serves the
  // latest good iteration: one found damaged is quarantined, and the one before it comes.
  std::optional<LoadedProfile> load_latest(std::size_t size, std::uint32_t committed);
  // Uploads `profile` as iteration k and commits it; retries a failed upload up to kUploadAttempts
  // times and a refused commit up to 20 times. False when stopped or given up (logged).
  bool commit(std::uint32_t k, const std::vector<double>& profile);

  // Memory said that retrying cannot help (its disk is full): the controller stops for good.
  bool fatal() const noexcept { return fatal_; }

  // A request, sent every second until its reply comes; nothing after kReplyDeadline (logged) or a stop.
  std::optional<Reply> request(MemoryRequestView req, const std::string& what);

 private:
  ControllerPort& port_;
  RequestIds& ids_;
  std::uint64_t lineage_ = 0;
  bool fatal_ = false;
};

}  // namespace pam::services
