// pam-rig-emulator: an emulated PAM rig behind a Modbus TCP I/O module, on 127.0.0.1, with the
// register map of the gateway's configuration (gateway.* of the same experiment file). For the
// gateway's tests and for trying the gateway without hardware. common/rig/README.md.
//   pam-rig-emulator [--config FILE] [--set key=value]... [--port N] [--record FILE] [--fault-at stuck@3]
//                    [--watchdog S] [--refuse-watchdog]
//   pam-rig-emulator inject --port N --fault stuck [--arg 0]
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "config/experiment_config.hpp"
#include "services/common/realtime.hpp"
#include "services/rig_emulator/modbus_server.hpp"
#include "util/version.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  using namespace pam;
  CLI::App app{"pam-rig-emulator: an emulated PAM rig behind a Modbus TCP I/O module on 127.0.0.1"};
  app.set_version_flag("--version", pam::util::version_text("pam-rig-emulator"));
  std::string config_file;
  std::vector<std::string> overrides;
  rig::EmulatorOptions eo;
  rig::ServerOptions so;
  so.port = -1;
  app.add_option("--config", config_file, "experiment file (its gateway.* keys are the register map)");
  app.add_option("--set", overrides, "override one key: key=value");
  app.add_option("--port", so.port, "TCP port on 127.0.0.1 (default: gateway.port)");
  app.add_option("--record", so.record_file, "CSV of every setpoint the valves receive");
  app.add_option("--duration", so.duration, "stop after this many seconds (0: until SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fault-at", so.fault_at, "NAME@SECONDS[:ARG]: inject a fault this long after the first write");
  app.add_option("--step", eo.step, "internal integration step [s]")->capture_default_str();
  app.add_option("--sensor-period", eo.sensor_period, "sensor update period [s]")->capture_default_str();
  app.add_option("--noise", eo.noise, "sensor noise amplitude, uniform +- [rad]")->capture_default_str();
  app.add_option("--valve-lag", eo.valve_lag, "first-order valve/pressure lag [s]; 0 = none")->capture_default_str();
  app.add_option(
         "--watchdog", eo.watchdog,
         "the module's watchdog as it leaves the factory: no write this long -> outputs to the safe values [s]; "
         "0 = none (the last setpoints stay); pam-plant sets it through gateway.module_watchdog_register")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--refuse-watchdog", eo.refuse_watchdog,
               "answer writes to gateway.module_watchdog_register and gateway.safe_l/r_register with a Modbus "
               "exception, as a module without them");
  app.add_option("--x1-start", eo.x1_start, "the joint at rest at this angle at start [rad]")->capture_default_str();
  app.add_option("--control-register", eo.control_register, "holding registers of the fault code and its argument")
      ->capture_default_str();
  auto* inject = app.add_subcommand("inject", "set the fault of a running emulator through its control register");
  std::string fault_name = "none", host = "127.0.0.1";
  int arg = 0;
  inject->fallthrough();  // --port and --control-register may follow the subcommand
  inject->add_option("--fault", fault_name, "none, stuck, dropout, delay, disconnect, jump, out-of-range, nan, stale")
      ->required();
  inject->add_option("--arg", arg, "delay/disconnect: ms; jump: mrad");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0
                            : 2;  // --help 0; a bad argument 2, as every pam-ilc binary (CLI11's own codes are 100+)
  }
  try {
    const config::Experiment e = config::load_experiment(config_file, overrides);
    if (so.port < 0) so.port = e.gateway.port;
    // The module's sensor period is what the gateway's configuration says it is, unless given.
    if (app.get_option("--sensor-period")->count() == 0 && e.gateway.sequence_period > 0.0)
      eo.sensor_period = e.gateway.sequence_period;
    if (*inject)
      return rig::inject_fault(host, so.port, eo.control_register, rig::emu_fault_from_name(fault_name), arg);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    services::enter_realtime(e, "pam-rig-emulator");
    so.control_register = eo.control_register;
    rig::EmulatorCore core(rig::emulator_setup(e), eo);
    spdlog::info(
        "rig emulator: step {} s, sensor every {} s, noise {} rad, valve lag {} s, factory watchdog {} s{}, "
        "watchdog register {}, safe-value registers {} and {}{}",
        eo.step, eo.sensor_period, eo.noise, eo.valve_lag, eo.watchdog, eo.watchdog > 0.0 ? "" : " (none)",
        e.gateway.module_watchdog_register, e.gateway.safe_l_register, e.gateway.safe_r_register,
        eo.refuse_watchdog ? " (refused: --refuse-watchdog)" : "");
    return rig::serve(core, so, g_stop);
  } catch (const config::ConfigError& err) {
    std::fprintf(stderr, "pam-rig-emulator: %s\n", err.what());
    return 2;
  } catch (const std::exception& err) {
    std::fprintf(stderr, "pam-rig-emulator: %s\n", err.what());
    return 1;
  }
}
