// The WebSocket side of pam-foxglove (websocketpp on standalone Asio, one thread of its own), apart
// from DDS: who may connect (foxglove_protocol.hpp), serverInfo and advertise on connection, each
// client's subscriptions, and publish(), which never waits for a client: a client whose unsent
// bytes exceed the queue bound drops that frame (counted), so a slow client loses its own frames
// and slows neither the others nor the run.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "services/foxglove/foxglove_protocol.hpp"

namespace pam::services::foxglove {

struct ServerOptions {
  std::string address = "127.0.0.1";
  int port = 8765;                              // 0: any free port (port() says which)
  std::vector<std::string> origins;             // page origins allowed besides this host's and Foxglove's app
  std::size_t queue_bytes = 8u << 20;           // per client: unsent bytes above which its frames are dropped
  std::size_t max_clients = 16;                 // more are refused (HTTP 503)
  std::string name = "pam-foxglove";            // serverInfo.name
  std::map<std::string, std::string> metadata;  // serverInfo.metadata
  std::string session_id;                       // serverInfo.sessionId
};

struct ServerStats {
  std::size_t clients = 0;
  std::uint64_t sent = 0;     // message frames handed to a client's socket
  std::uint64_t dropped = 0;  // message frames a client's full queue did not take
  std::uint64_t refused = 0;  // connections refused (Origin, subprotocol, too many clients)
};

class Server {
 public:
  // Listens at once; std::runtime_error naming the address when it cannot (a port in use).
  Server(std::vector<Channel> channels, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;
  void start();  // serves on a thread of its own
  void stop();   // closes every connection (going away), then the thread ends

  const std::vector<Channel>& channels() const;
  // The channels some client subscribes to (pam-foxglove reads only those topics).
  std::set<std::uint32_t> wanted() const;
  // One DDS sample of `channel` (CDR bytes, source time in ns) to every client subscribed to it.
  void publish(std::uint32_t channel, std::uint64_t time_ns, const std::uint8_t* data, std::size_t n);
  // A new serverInfo (new sessionId) to every client: Foxglove's app starts its timeline afresh.
  void new_session(const std::string& session_id);
  ServerStats stats() const;
  // Frames dropped per client since the last call: (its remote address, how many), for the log.
  std::vector<std::pair<std::string, std::uint64_t>> take_drops();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pam::services::foxglove
