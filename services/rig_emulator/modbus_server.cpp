#include "services/rig_emulator/modbus_server.hpp"

#include <modbus/modbus.h>
#include <spdlog/spdlog.h>
#include <sys/select.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>
#include <vector>

#include "util/clock.hpp"

namespace pam::rig {

namespace {

double mono() { return util::monotonic_seconds(); }

struct Scheduled {
  bool pending = false;
  EmuFault fault = EmuFault::None;
  double after = 0.0;
  int arg = 0;
};

Scheduled parse_fault_at(const std::string& s) {
  Scheduled f;
  if (s.empty()) return f;
  const auto at = s.find('@');
  if (at == std::string::npos) throw std::invalid_argument("--fault-at expects NAME@SECONDS[:ARG], got '" + s + "'");
  f.fault = emu_fault_from_name(s.substr(0, at));
  const auto colon = s.find(':', at);
  f.after = std::stod(s.substr(at + 1, colon == std::string::npos ? std::string::npos : colon - at - 1));
  if (colon != std::string::npos) f.arg = std::stoi(s.substr(colon + 1));
  f.pending = true;
  return f;
}

// A request held back by the delay fault until it is due.
struct Delayed {
  int fd;
  double due;
  std::vector<std::uint8_t> query;
};

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

}  // namespace

int serve(EmulatorCore& core, const ServerOptions& o, const std::atomic<bool>& stop) {
  const int control_register = o.control_register;
  Scheduled scheduled = parse_fault_at(o.fault_at);
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", o.port);  // loopback only, whatever the config says
  if (!ctx) throw std::runtime_error(std::string("modbus_new_tcp: ") + modbus_strerror(errno));
  modbus_mapping_t* map = modbus_mapping_new(0, 0, core.holding_count(), core.input_count());
  const int listener = modbus_tcp_listen(ctx, 4);
  if (listener < 0) {
    const std::string err = modbus_strerror(errno);
    modbus_mapping_free(map);
    modbus_free(ctx);
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(o.port) + ": " + err);
  }
  std::ofstream record;
  if (!o.record_file.empty()) {
    const bool fresh = !std::ifstream(o.record_file).good();  // a restarted emulator appends
    record.open(o.record_file, std::ios::app);
    if (fresh) record << "t_wall,left_counts,right_counts,u_l,u_r,by_watchdog,in_range\n";
  }
  spdlog::info("listening on 127.0.0.1:{} ({} holding, {} input registers)", o.port, core.holding_count(),
               core.input_count());
  std::set<int> clients;
  // Time 0 of the joint and of the record, read together: the record's wall times are what a test
  // compares with its own (a kill, a clear). Read before enter_realtime's mlockall instead, they
  // were 23 ms early beside a busy test, and plant_killed saw the module's watchdog "too soon".
  const double t0 = mono();
  core.set_wall_offset(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  double first_write = -1.0, reconnect_after = 0.0;
  std::uint64_t requests = 0, dropped = 0, writes = 0;
  std::vector<std::uint8_t> query(MODBUS_TCP_MAX_ADU_LENGTH);
  auto close_all = [&] {
    for (int fd : clients) ::close(fd);
    clients.clear();
  };
  auto flush = [&] {
    for (const auto& r : core.take_record()) {
      if (!r.by_watchdog) ++writes;
      if (record.is_open()) {
        char line[160];
        std::snprintf(line, sizeof line, "%.6f,%u,%u,%.4f,%.4f,%d,%d\n", r.t, r.left, r.right, r.u_l, r.u_r,
                      r.by_watchdog ? 1 : 0, r.in_range ? 1 : 0);
        record << line;
      }
    }
    if (record.is_open()) record.flush();
    for (const auto& ev : core.take_events()) spdlog::warn("{}", ev);
  };
  // A request answered: the registers read or written, the reply sent on its connection.
  auto answer = [&](int fd, std::uint8_t* q, int len) {
    modbus_set_socket(ctx, fd);
    const double t = mono() - t0;
    core.advance(t);
    const int header = modbus_get_header_length(ctx);
    const std::uint8_t function = q[static_cast<std::size_t>(header)];
    const std::uint8_t* body = &q[static_cast<std::size_t>(header) + 1];
    bool ok = true;
    if (function == MODBUS_FC_WRITE_SINGLE_REGISTER) {
      const std::uint16_t v = be16(body + 2);
      ok = core.write_holding(be16(body), &v, 1, t);
    } else if (function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
      const int addr = be16(body), count = be16(body + 2);
      std::vector<std::uint16_t> v(static_cast<std::size_t>(std::max(count, 0)));
      for (int i = 0; i < count && 5 + 2 * i + 1 < len; ++i) v[static_cast<std::size_t>(i)] = be16(body + 5 + 2 * i);
      ok = count > 0 && core.write_holding(addr, v.data(), count, t);
    }
    if (ok && first_write < 0.0 &&
        (function == MODBUS_FC_WRITE_SINGLE_REGISTER || function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS))
      first_write = t;
    core.read_holding(0, map->tab_registers, core.holding_count());
    core.read_input(0, map->tab_input_registers, core.input_count());
    if (!ok)
      modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
    else
      modbus_reply(ctx, q, len, map);
  };
  std::vector<Delayed> delayed;  // requests held back by the delay fault, oldest first
  int rc_exit = 0;
  while (!stop) {
    const double now = mono() - t0;
    if (o.duration > 0.0 && now > o.duration) break;
    core.advance(now);
    if (scheduled.pending && first_write >= 0.0 && now - first_write >= scheduled.after) {
      core.set_fault(scheduled.fault, scheduled.arg, now);
      scheduled.pending = false;
    }
    if (core.fault() == EmuFault::Disconnect) {
      if (reconnect_after == 0.0) {
        close_all();
        reconnect_after = now + (core.fault_arg() > 0 ? core.fault_arg() : 1000.0) * 1e-3;
      } else if (now >= reconnect_after) {
        core.set_fault(EmuFault::None, 0, now);
        reconnect_after = 0.0;
      }
    }
    flush();
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(listener, &fds);
    int maxfd = listener;
    for (int fd : clients) {
      FD_SET(fd, &fds);
      maxfd = std::max(maxfd, fd);
    }
    timeval tv{0, 1000};  // the joint advances at least every millisecond
    const int n = select(maxfd + 1, &fds, nullptr, nullptr, &tv);
    if (n < 0) {
      if (errno == EINTR) continue;
      spdlog::error("select: {}", std::strerror(errno));
      rc_exit = 1;
      break;
    }
    if (n > 0 && FD_ISSET(listener, &fds)) {
      int s = listener;
      modbus_set_socket(ctx, s);
      const int fd = modbus_tcp_accept(ctx, &s);
      if (fd >= 0) {
        if (core.fault() == EmuFault::Disconnect)
          ::close(fd);
        else
          clients.insert(fd);
      }
    }
    for (auto it = clients.begin(); it != clients.end();) {
      const int fd = *it;
      if (!FD_ISSET(fd, &fds)) {
        ++it;
        continue;
      }
      modbus_set_socket(ctx, fd);
      const int len = modbus_receive(ctx, query.data());
      if (len <= 0) {  // closed by the client, or garbage: its delayed replies go nowhere
        ::close(fd);
        delayed.erase(std::remove_if(delayed.begin(), delayed.end(), [fd](const Delayed& d) { return d.fd == fd; }),
                      delayed.end());
        it = clients.erase(it);
        continue;
      }
      ++it;
      ++requests;
      const int header = modbus_get_header_length(ctx);
      const std::uint8_t function = query[static_cast<std::size_t>(header)];
      const std::uint8_t* body = &query[static_cast<std::size_t>(header) + 1];
      // The control registers are the test's side channel: always served, whatever the fault.
      const bool control =
          (function == MODBUS_FC_WRITE_SINGLE_REGISTER || function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) &&
          (be16(body) == control_register || be16(body) == control_register + 1);
      if (!control && (core.fault() == EmuFault::Dropout || core.fault() == EmuFault::Disconnect)) {
        ++dropped;
        continue;
      }
      if (!control && core.fault() == EmuFault::Delay) {
        // Answered later, without holding up the other connections (a test's inject among them):
        // a sleep here once queued the gateway's reconnections behind one another, and a clear
        // took 4.4 s to get through (seen failing 30 tries on a slower machine).
        const double ms = core.fault_arg() > 0 ? core.fault_arg() : 200.0;
        delayed.push_back({fd, mono() - t0 + ms * 1e-3, std::vector<std::uint8_t>(query.begin(), query.begin() + len)});
        continue;
      }
      answer(fd, query.data(), len);
    }
    // The delayed requests that are due, in the order they came.
    const double due_now = mono() - t0;
    while (!delayed.empty() && delayed.front().due <= due_now) {
      Delayed d = std::move(delayed.front());
      delayed.erase(delayed.begin());
      answer(d.fd, d.query.data(), static_cast<int>(d.query.size()));
    }
  }
  core.advance(mono() - t0);
  flush();
  spdlog::info("stopped: {} requests, {} valve writes, {} out of range, {} watchdog trips, {} requests dropped",
               requests, writes, core.out_of_range_writes(), core.watchdog_trips(), dropped);
  close_all();
  ::close(listener);
  modbus_mapping_free(map);
  modbus_free(ctx);
  return rc_exit;
}

int inject_fault(const std::string& host, int port, int control_register, EmuFault f, int arg) {
  modbus_t* ctx = modbus_new_tcp(host.c_str(), port);
  if (!ctx || modbus_connect(ctx) != 0) {
    std::fprintf(stderr, "pam-rig-emulator inject: cannot connect to %s:%d: %s\n", host.c_str(), port,
                 modbus_strerror(errno));
    if (ctx) modbus_free(ctx);
    return 1;
  }
  const std::uint16_t v[2] = {static_cast<std::uint16_t>(f), static_cast<std::uint16_t>(arg)};
  const int rc = modbus_write_registers(ctx, control_register, 2, v);
  if (rc != 2) std::fprintf(stderr, "pam-rig-emulator inject: write failed: %s\n", modbus_strerror(errno));
  modbus_close(ctx);
  modbus_free(ctx);
  return rc == 2 ? 0 : 1;
}

}  // namespace pam::rig
