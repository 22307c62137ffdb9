#include "services/foxglove/foxglove_server.hpp"

#include <spdlog/spdlog.h>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace pam::services::foxglove {

namespace detail {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct Client {
  std::string remote;
  Subscriptions subscriptions;
  std::uint64_t dropped = 0, dropped_said = 0;
};
}  // namespace detail
using detail::Client;
using detail::Hdl;
using detail::WsServer;

struct Server::Impl {
  std::vector<Channel> channels;
  std::set<std::uint32_t> ids;
  ServerOptions o;
  WsServer ws;
  std::thread thread;
  mutable std::mutex m;
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;
  std::size_t pending = 0;  // connections accepted by validate() and not yet open or failed
  ServerStats stats;
  std::condition_variable done_cv;
  bool done = true;

  void send_text(Hdl h, const std::string& s) {
    websocketpp::lib::error_code ec;
    ws.send(h, s, websocketpp::frame::opcode::text, ec);
  }

  bool validate(Hdl h) {
    auto con = ws.get_con_from_hdl(h);
    const std::string origin = con->get_origin();
    const auto proto = choose_subprotocol(con->get_requested_subprotocols());
    std::lock_guard<std::mutex> l(m);
    const std::string who = con->get_remote_endpoint();
    if (!origin_allowed(origin, o.origins)) {
      ++stats.refused;
      spdlog::warn("refused {}: a page of origin '{}' (allowed: this host, https://app.foxglove.dev, --ws-origin)", who,
                   origin);
      con->set_status(websocketpp::http::status_code::forbidden);
      return false;
    }
    if (!proto) {
      ++stats.refused;
      spdlog::warn("refused {}: no subprotocol pam-foxglove speaks (foxglove.sdk.v1, foxglove.websocket.v1)", who);
      con->set_status(websocketpp::http::status_code::bad_request);
      return false;
    }
    if (clients.size() + pending >= o.max_clients) {
      ++stats.refused;
      spdlog::warn("refused {}: {} clients already (--ws-clients)", who, o.max_clients);
      con->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
    ++pending;
    con->select_subprotocol(*proto);
    return true;
  }

  void open(Hdl h) {
    auto con = ws.get_con_from_hdl(h);
    std::string info;
    {
      std::lock_guard<std::mutex> l(m);
      if (pending > 0) --pending;
      clients[h].remote = con->get_remote_endpoint();
      stats.clients = clients.size();
      info = server_info_json(o.name, o.session_id, o.metadata);
      spdlog::info("client {} connected ({}; {} now)", clients[h].remote, con->get_subprotocol(), clients.size());
    }
    send_text(h, info);
    send_text(h, advertise_json(channels));
  }

  void gone(Hdl h, bool failed) {
    std::lock_guard<std::mutex> l(m);
    auto it = clients.find(h);
    if (it == clients.end()) {
      if (failed && pending > 0) --pending;  // failed before it opened
      return;
    }
    spdlog::info("client {} left ({} frames dropped for it in all)", it->second.remote, it->second.dropped);
    clients.erase(it);
    stats.clients = clients.size();
  }

  void message(Hdl h, WsServer::message_ptr msg) {
    std::vector<std::string> replies;
    {
      std::lock_guard<std::mutex> l(m);
      auto it = clients.find(h);
      if (it == clients.end()) return;
      if (msg->get_opcode() == websocketpp::frame::opcode::text)
        replies = it->second.subscriptions.handle(msg->get_payload(), ids);
      else
        replies = {status_json(2, "pam-foxglove is read-only: binary client messages (clientPublish) are not offered")};
    }
    for (const auto& r : replies) send_text(h, r);
  }
};

Server::Server(std::vector<Channel> channels, ServerOptions options) : impl_(std::make_unique<Impl>()) {
  auto& i = *impl_;
  i.channels = std::move(channels);
  for (const auto& c : i.channels) i.ids.insert(c.id);
  i.o = std::move(options);
  i.ws.clear_access_channels(websocketpp::log::alevel::all);
  i.ws.clear_error_channels(websocketpp::log::elevel::all);
  i.ws.init_asio();
  i.ws.set_reuse_addr(true);
  i.ws.set_max_message_size(64 * 1024);  // a client's requests are small JSON
  i.ws.set_validate_handler([&i](Hdl h) { return i.validate(h); });
  i.ws.set_open_handler([&i](Hdl h) { i.open(h); });
  i.ws.set_close_handler([&i](Hdl h) { i.gone(h, false); });
  i.ws.set_fail_handler([&i](Hdl h) { i.gone(h, true); });
  i.ws.set_message_handler([&i](Hdl h, WsServer::message_ptr m) { i.message(h, m); });
  websocketpp::lib::error_code ec;
  asio::error_code aec;
  const auto address = asio::ip::make_address(i.o.address, aec);
  if (aec) throw std::runtime_error("foxglove: '" + i.o.address + "' is not an IP address (--ws-address)");
  i.ws.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(i.o.port)), ec);
  if (ec)
    throw std::runtime_error("foxglove: cannot listen on " + i.o.address + ":" + std::to_string(i.o.port) + ": " +
                             ec.message());
  i.ws.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove: cannot accept on " + i.o.address + ": " + ec.message());
}

Server::~Server() { stop(); }

int Server::port() const {
  websocketpp::lib::asio::error_code ec;
  const auto ep = impl_->ws.get_local_endpoint(ec);
  return ec ? -1 : ep.port();
}

void Server::start() {
  auto& i = *impl_;
  if (i.thread.joinable()) return;
  i.done = false;
  i.thread = std::thread([&i] {
    try {
      i.ws.run();
    } catch (const std::exception& e) {
      spdlog::error("foxglove server: {}", e.what());
    }
    std::lock_guard<std::mutex> l(i.m);
    i.done = true;
    i.done_cv.notify_all();
  });
}

void Server::stop() {
  auto& i = *impl_;
  if (!i.thread.joinable()) return;
  websocketpp::lib::error_code ec;
  i.ws.stop_listening(ec);
  std::vector<Hdl> all;
  {
    std::lock_guard<std::mutex> l(i.m);
    for (const auto& [h, c] : i.clients) all.push_back(h);
  }
  for (auto& h : all) i.ws.close(h, websocketpp::close::status::going_away, "pam-foxglove stops", ec);
  {
    std::unique_lock<std::mutex> l(i.m);  // the closing handshakes, 1 s at most
    i.done_cv.wait_for(l, std::chrono::seconds(1), [&i] { return i.done; });
  }
  i.ws.stop();
  i.thread.join();
}

const std::vector<Channel>& Server::channels() const { return impl_->channels; }

std::set<std::uint32_t> Server::wanted() const {
  std::lock_guard<std::mutex> l(impl_->m);
  std::set<std::uint32_t> out;
  for (const auto& [h, c] : impl_->clients) {
    const auto s = c.subscriptions.channels();
    out.insert(s.begin(), s.end());
  }
  return out;
}

void Server::publish(std::uint32_t channel, std::uint64_t time_ns, const std::uint8_t* data, std::size_t n) {
  auto& i = *impl_;
  std::lock_guard<std::mutex> l(i.m);
  for (auto& [h, c] : i.clients) {
    for (const std::uint32_t sub : c.subscriptions.of(channel)) {
      websocketpp::lib::error_code ec;
      auto con = i.ws.get_con_from_hdl(h, ec);
      if (ec || !con) continue;
      if (con->get_buffered_amount() + n + 13 > i.o.queue_bytes) {
        ++c.dropped;
        ++i.stats.dropped;
        continue;
      }
      con->send(message_frame(sub, time_ns, data, n), websocketpp::frame::opcode::binary);
      ++i.stats.sent;
    }
  }
}

void Server::new_session(const std::string& session_id) {
  auto& i = *impl_;
  std::vector<Hdl> all;
  std::string info;
  {
    std::lock_guard<std::mutex> l(i.m);
    i.o.session_id = session_id;
    info = server_info_json(i.o.name, i.o.session_id, i.o.metadata);
    for (const auto& [h, c] : i.clients) all.push_back(h);
  }
  for (auto& h : all) i.send_text(h, info);
}

ServerStats Server::stats() const {
  std::lock_guard<std::mutex> l(impl_->m);
  return impl_->stats;
}

std::vector<std::pair<std::string, std::uint64_t>> Server::take_drops() {
  std::lock_guard<std::mutex> l(impl_->m);
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (auto& [h, c] : impl_->clients) {
    if (c.dropped == c.dropped_said) continue;
    out.emplace_back(c.remote, c.dropped - c.dropped_said);
    c.dropped_said = c.dropped;
  }
  return out;
}

}  // namespace pam::services::foxglove
