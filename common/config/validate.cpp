// Cross-key validation of an experiment and the reference it describes.
#include <cmath>

#include "config/experiment_config.hpp"
#include "config/law_config.hpp"
#include "config/schema.hpp"
#include "io/reference_csv.hpp"

namespace pam::config {

using namespace schema_detail;

void validate(Experiment& e) {
  auto& a = e.law.adaptive;
  const std::uint64_t n = e.trial.samples();
  if (n < 2 || std::abs(static_cast<double>(n) * e.trial.period - e.trial.duration) > 1e-9 * e.trial.duration)
    fail("trial.duration", fmt(e.trial.duration),
         "must be a whole multiple (at least 2) of trial.period = " + fmt(e.trial.period) + " s");
  if (!(a.w_min < a.w_max)) fail("law.bounds.w_min", fmt(a.w_min), "must be below law.bounds.w_max = " + fmt(a.w_max));
  if (!(a.theta_min < a.theta_max))
    fail("law.bounds.theta_min", fmt(a.theta_min), "must be below law.bounds.theta_max = " + fmt(a.theta_max));
  if (!(e.plant.valves.v_min < e.plant.valves.v_max))
    fail("valves.v_min", fmt(e.plant.valves.v_min), "must be below valves.v_max = " + fmt(e.plant.valves.v_max));
  if (e.plant.pam.u_o < e.plant.valves.v_min || e.plant.pam.u_o > e.plant.valves.v_max)
    fail("valves.u_o", fmt(e.plant.pam.u_o),
         "the preload must lie in [valves.v_min, valves.v_max] = [" + fmt(e.plant.valves.v_min) + ", " +
             fmt(e.plant.valves.v_max) + "] V (it is the safe output)");
  for (int i = 0; i < 2; ++i) {
    const auto& c = a.fuzzy[static_cast<std::size_t>(i)].centres;
    const std::string key = std::string("law.fuzzy.") + (i == 0 ? "x1" : "x2") + ".centres";
    if (c.empty() || c.size() > 64) fail(key, std::to_string(c.size()) + " centres", "needs 1 to 64 centres");
    for (std::size_t j = 1; j < c.size(); ++j)
      if (!(c[j] > c[j - 1])) fail(key, fmt(c[j]), "centres must be strictly increasing");
  }
  if (e.rig.empty() || e.rig.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                           std::string::npos)
    fail("rig", e.rig, "must be a non-empty name of letters, digits, '-' and '_' (it becomes part of topic names)");
  if (e.reference.kind == "csv" && e.reference.file.empty())
    fail("reference.file", "", "reference.kind is csv, so a trajectory file is required");
  if (e.plant_backend == "gateway") {
    const auto& g = e.gateway;
    if (e.plant_service.clock != "realtime")
      fail("plant.clock", e.plant_service.clock, "plant.backend gateway drives a real rig: it needs plant.clock realtime");
    if (g.angle_direction == 0) fail("gateway.angle_direction", "0", "must be +1 or -1");
    if (!(g.angle_min < g.angle_max))
      fail("gateway.angle_min", fmt(g.angle_min), "must be below gateway.angle_max = " + fmt(g.angle_max));
    if (g.valve_l_register == g.valve_r_register)
      fail("gateway.valve_r_register", std::to_string(g.valve_r_register), "must differ from gateway.valve_l_register");
    for (double v : {e.plant.valves.v_min, e.plant.valves.v_max}) {
      const double counts = g.valve_offset_counts + v * g.valve_counts_per_volt;
      if (counts < 0.0 || counts > 65535.0)
        fail("gateway.valve_counts_per_volt", fmt(g.valve_counts_per_volt),
             "maps " + fmt(v) + " V (valves.v_min/v_max) to " + fmt(counts) + " counts, outside a register's 0..65535");
    }
    if (g.safe_output == "vent" && e.plant.valves.v_min > 0.0)
      fail("gateway.safe_output", "vent", "vents at 0 V, below valves.v_min = " + fmt(e.plant.valves.v_min) + " V");
    if (g.response_timeout >= g.stale_time)
      fail("gateway.response_timeout", fmt(g.response_timeout),
           "must be below gateway.stale_time = " + fmt(g.stale_time) + " s, or a slow reply is never noticed in time");
  }
  const auto& r = a.robust;
  if (r.q_cutoff_hz > 0.0 && r.q_cutoff_hz >= 0.5 / e.trial.period)
    fail("law.robust.q_cutoff_hz", fmt(r.q_cutoff_hz),
         "must be below the Nyquist frequency 1/(2 trial.period) = " + fmt(0.5 / e.trial.period) + " Hz");
  if (r.learn_after >= e.trial.duration)
    fail("law.robust.learn_after", fmt(r.learn_after),
         "must be below trial.duration = " + fmt(e.trial.duration) + " s, or nothing is ever learned");
  // Each law's own cross-key checks, then the values it shares with the trial, the valves and the
  // other laws' keys (its row in keys_law.cpp's law table): every law's, as every law's keys are set.
  for (const LawConfig& law : law_configs())
    if (law.check) law.check(e);
  for (const LawConfig& law : law_configs())
    if (law.share) law.share(e);
  if (e.reference.kind == "csv") {
    const auto ref = make_reference(e);
    (void)ref;
  }
}

std::unique_ptr<math::Reference> make_reference(const Experiment& e) {
  if (e.reference.kind == "cosine")
    return std::make_unique<math::CosineReference>(e.reference.amplitude, e.reference.period, e.reference.offset);
  try {
    auto table = io::load_reference_csv(e.reference.file);
    if (table->start_time() > 0.0 || table->end_time() < e.trial.duration - e.trial.period)
      fail("reference.file", e.reference.file,
           "the trajectory covers [" + fmt(table->start_time()) + ", " + fmt(table->end_time()) +
               "] s but the trial needs [0, " + fmt(e.trial.duration - e.trial.period) + "] s");
    return table;
  } catch (const io::CsvError& ex) {
    fail("reference.file", e.reference.file, ex.what());
  }
}

}  // namespace pam::config
