// How fast the gateway's Modbus TCP exchange goes against an I/O module (pam-rig-emulator on
// 127.0.0.1, or a real module): one period = write both setpoints (function 16) + read the angle
// and the sequence counter (function 4), as pam-plant does. Prints the per-period time.
//   modbus_poll_bench [--config FILE] [--set k=v]... [--periods N]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "config/experiment_config.hpp"
#include "rig/modbus_driver.hpp"
#include "rig/register_codec.hpp"

int main(int argc, char** argv) {
  using namespace pam;
  CLI::App app{"modbus_poll_bench: write setpoints + read the angle, as fast as possible"};
  std::string config_file;
  std::vector<std::string> sets;
  int periods = 20000;
  app.add_option("--config", config_file);
  app.add_option("--set", sets);
  app.add_option("--periods", periods)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const config::Experiment e = config::load_experiment(config_file, sets);
  rig::ModbusTcpDriver io(e.gateway);
  try {
    io.open(rig::module_safety(e.gateway, e.plant.pam.u_o));
  } catch (const std::exception& err) {
    std::fprintf(stderr, "%s\n", err.what());
    return 1;
  }
  const std::uint16_t c = rig::volts_to_counts(e.plant.pam.u_o, e.gateway);
  std::vector<double> us(static_cast<std::size_t>(periods));
  int failed = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < periods; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!io.write_valves(c, c)) ++failed;
    if (!io.read_sensor().ok) ++failed;
    us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[static_cast<std::size_t>(p * static_cast<double>(us.size() - 1))]; };
  std::printf(
      "%s: %d periods (write 2 + read 3 registers) in %.2f s = %.0f periods/s; per period median %.0f us, "
      "p99 %.0f us, p99.9 %.0f us, max %.0f us; %d failed requests\n",
      io.describe().c_str(), periods, total, periods / total, q(0.5), q(0.99), q(0.999), us.back(), failed);
  io.close();
  return failed == 0 ? 0 : 1;
}
