// The keys of the rig, the trial, the reference and the law (and its robust variant), each with its
// default (the value in Experiment{}), unit, accepted range and a one-line description. Adding a key:
// one push_back here (for a key added after stored lineages exist, hashed_only_if_changed = true).
// At the end, the config side of the law registry (law_config.hpp): a row per law saying which of
// these keys define its lineage, what it shares and what it checks. Adding a law: its keys and its row.
#include <cmath>
#include <stdexcept>

#include "config/law_config.hpp"
#include "config/schema.hpp"
#include "math/law_factory.hpp"

namespace pam::config::schema_detail {

void add_law_keys(std::vector<Entry>& s) {
  // --- rig and trial
  {
    Entry e;
    e.key = "rig";
    e.kind = Kind::Text;
    e.description = "name of the rig (part of topic names and of the learning lineage)";
    e.set_text = [](Experiment& x, const std::string& v) { x.rig = v; };
    e.get = [](const Experiment& x) { return x.rig; };
    s.push_back(e);
  }
  s.push_back(positive(
      "trial.duration", [](Experiment& x) -> double& { return x.trial.duration; }, "s", "length T of one iteration"));
  s.push_back(real(
      "trial.period", [](Experiment& x) -> double& { return x.trial.period; }, 1e-6, 0.1, false, false, "s",
      "control period Ts (one sample); see common/math/PAPER.md: Period sweep"));
  {
    Entry e;
    e.key = "trial.iterations";
    e.kind = Kind::Integer;
    e.lo = 1, e.hi = 1000000;
    e.description = "number of iterations to run";
    e.set_number = [](Experiment& x, double v) { x.trial.iterations = static_cast<std::uint32_t>(v); };
    e.get = [](const Experiment& x) { return std::to_string(x.trial.iterations); };
    s.push_back(e);
  }
  {
    Entry e;
    e.key = "trial.seed";
    e.kind = Kind::Integer;
    e.lo = 0, e.hi = 9007199254740992.0;  // 2^53: every seed is exact in the file and the flag
    e.description = "seed of every random number (initial state, disturbance noise)";
    e.set_number = [](Experiment& x, double v) { x.trial.seed = static_cast<std::uint64_t>(v); };
    e.get = [](const Experiment& x) { return std::to_string(x.trial.seed); };
    s.push_back(e);
  }
  // --- reference
  {
    Entry e;
    e.key = "reference.kind";
    e.kind = Kind::Text;
    e.choices = {"cosine", "csv"};
    e.description = "cosine: offset + amplitude cos(2 pi t / period); csv: a table from reference.file";
    e.set_text = [](Experiment& x, const std::string& v) { x.reference.kind = v; };
    e.get = [](const Experiment& x) { return x.reference.kind; };
    s.push_back(e);
  }
  s.push_back(any(
      "reference.amplitude", [](Experiment& x) -> double& { return x.reference.amplitude; }, "rad",
      "cosine amplitude (Section V: 0.5)"));
  s.push_back(positive(
      "reference.period", [](Experiment& x) -> double& { return x.reference.period; }, "s",
      "cosine period (Section V: 5, i.e. pi t / 2.5)"));
  s.push_back(any(
      "reference.offset", [](Experiment& x) -> double& { return x.reference.offset; }, "rad", "cosine offset"));
  {
    Entry e;
    e.key = "reference.file";
    e.kind = Kind::Text;
    e.description =
        "CSV trajectory (header, then time[s],angle[rad][,velocity][,acceleration]); relative to the experiment file";
    e.set_text = [](Experiment& x, const std::string& v) { x.reference.file = v; };
    e.get = [](const Experiment& x) { return x.reference.file; };
    s.push_back(e);
  }
  // --- law
  {
    Entry e;
    e.key = "law.name";
    e.kind = Kind::Text;
    e.choices = math::law_names();
    for (const math::LawEntry& l : math::law_table())  // "blf (22)-(28), unconstrained (59)-(65), ..."
      e.description += (e.description.empty() ? "" : ", ") + std::string(l.name) + " " + l.summary;
    e.set_text = [](Experiment& x, const std::string& v) { x.law.kind = math::law_entry(v).kind; };
    e.get = [](const Experiment& x) { return std::string(math::law_name(x.law.kind)); };
    s.push_back(e);
  }
  s.push_back(positive(
      "law.lambda", [](Experiment& x) -> double& { return x.law.adaptive.lambda; }, "1/s",
      "filtering error s = lambda e1 + e2"));
  s.push_back(positive(
      "law.mu", [](Experiment& x) -> double& { return x.law.adaptive.mu; }, "1/s",
      "decay of the boundary layer phi = |s(0)| e^{-mu t} (13)"));
  s.push_back(positive(
      "law.gamma1", [](Experiment& x) -> double& { return x.law.adaptive.gamma1; }, "", "feedback gain (23)"));
  s.push_back(positive(
      "law.gamma2", [](Experiment& x) -> double& { return x.law.adaptive.gamma2; }, "", "learning gain of w (25)"));
  s.push_back(positive(
      "law.gamma3", [](Experiment& x) -> double& { return x.law.adaptive.gamma3; }, "",
      "learning gain of the fuzzy weights theta (26)"));
  s.push_back(positive(
      "law.gamma4", [](Experiment& x) -> double& { return x.law.adaptive.gamma4; }, "", "learning gain of rho (27)"));
  s.push_back(positive(
      "law.gamma5", [](Experiment& x) -> double& { return x.law.adaptive.gamma5; }, "",
      "learning gain of varrho (28)"));
  s.push_back(positive(
      "law.b_s", [](Experiment& x) -> double& { return x.law.adaptive.b_s; }, "rad/s",
      "barrier: |s_phi| < b_s on every iteration (15)"));
  s.push_back(positive(
      "law.eta", [](Experiment& x) -> double& { return x.law.adaptive.eta; }, "rad/s",
      "fixed boundary layer of fixed-layer (Comparison B)"));
  s.push_back(any(
      "law.bounds.w_min", [](Experiment& x) -> double& { return x.law.adaptive.w_min; }, "",
      "lower sat bound of w (25)"));
  s.push_back(any(
      "law.bounds.w_max", [](Experiment& x) -> double& { return x.law.adaptive.w_max; }, "",
      "upper sat bound of w (25)"));
  s.push_back(any(
      "law.bounds.theta_min", [](Experiment& x) -> double& { return x.law.adaptive.theta_min; }, "",
      "lower sat bound of theta (26)"));
  s.push_back(any(
      "law.bounds.theta_max", [](Experiment& x) -> double& { return x.law.adaptive.theta_max; }, "",
      "upper sat bound of theta (26)"));
  s.push_back(positive(
      "law.bounds.rho_max", [](Experiment& x) -> double& { return x.law.adaptive.rho_max; }, "",
      "upper sat bound of rho (27); true rho = g2/g1 = 0.008"));
  s.push_back(positive(
      "law.bounds.varrho_max", [](Experiment& x) -> double& { return x.law.adaptive.varrho_max; }, "",
      "upper sat bound of varrho (28)"));
  for (int input = 0; input < 2; ++input) {
    const std::string name = input == 0 ? "x1" : "x2";
    Entry c;
    c.key = "law.fuzzy." + name + ".centres";
    c.kind = Kind::RealList;
    c.unit = input == 0 ? "rad" : "rad/s";
    c.description = "centres of the Gaussian sets on " + name + " (Section V: -1.5..1.5 step 0.5)";
    c.set_list = [input](Experiment& x, const std::vector<double>& v) { x.law.adaptive.fuzzy[input].centres = v; };
    c.get = [input](const Experiment& x) {
      std::string t = "[";
      for (std::size_t i = 0; i < x.law.adaptive.fuzzy[input].centres.size(); ++i)
        t += (i ? ", " : "") + fmt(x.law.adaptive.fuzzy[input].centres[i]);
      return t + "]";
    };
    s.push_back(c);
    Entry w;
    w.key = "law.fuzzy." + name + ".width";
    w.kind = Kind::Real;
    w.lo = 0, w.lo_open = true;
    w.unit = c.unit;
    w.description = "width (standard deviation) of the Gaussian sets on " + name;
    w.set_number = [input](Experiment& x, double v) { x.law.adaptive.fuzzy[input].width = v; };
    w.get = [input](const Experiment& x) { return fmt(x.law.adaptive.fuzzy[input].width); };
    s.push_back(w);
  }
  {
    Entry e;
    e.key = "law.safeguard.mode";
    e.kind = Kind::Text;
    e.choices = {"off", "cap", "normalize"};
    e.description = "discrete-time safeguard of blf: off (paper as printed), cap, normalize";
    e.set_text = [](Experiment& x, const std::string& v) {
      x.law.adaptive.safeguard = v == "cap"         ? math::SafeguardMode::Cap
                                 : v == "normalize" ? math::SafeguardMode::Normalize
                                                    : math::SafeguardMode::Off;
    };
    e.get = [](const Experiment& x) {
      switch (x.law.adaptive.safeguard) {
        case math::SafeguardMode::Cap: return std::string("cap");
        case math::SafeguardMode::Normalize: return std::string("normalize");
        default: return std::string("off");
      }
    };
    s.push_back(e);
  }
  s.push_back(real(
      "law.safeguard.kappa", [](Experiment& x) -> double& { return x.law.adaptive.kappa; }, 0.0, 2.0, true, true, "",
      "bound of the per-sample learning loop gain"));
  s.push_back(positive(
      "law.safeguard.g1_max", [](Experiment& x) -> double& { return x.law.adaptive.g1_max; }, "",
      "upper bound of the input gain g1 (Section V: g1 = 3.6)"));
  s.push_back(real(
      "law.pd_ilc.kp", [](Experiment& x) -> double& { return x.law.pd_ilc.kp; }, 0, INFINITY, false, false, "V/rad",
      "pd-ilc learning gain on e1"));
  s.push_back(real(
      "law.pd_ilc.kd", [](Experiment& x) -> double& { return x.law.pd_ilc.kd; }, 0, INFINITY, false, false, "V s/rad",
      "pd-ilc learning gain on e2"));
  s.push_back(real(
      "law.pd_ilc.kp_fb", [](Experiment& x) -> double& { return x.law.pd_ilc.kp_fb; }, 0, INFINITY, false, false,
      "V/rad", "pd-ilc current-iteration feedback gain on e1"));
  s.push_back(real(
      "law.pd_ilc.kd_fb", [](Experiment& x) -> double& { return x.law.pd_ilc.kd_fb; }, 0, INFINITY, false, false,
      "V s/rad", "pd-ilc current-iteration feedback gain on e2"));
  s.push_back(real(
      "law.pd_ilc.q_cutoff_hz", [](Experiment& x) -> double& { return x.law.pd_ilc.q_cutoff_hz; }, 0, INFINITY, false,
      false, "Hz", "zero-phase Q filter cut-off between iterations; 0 = off"));
  // --- the robust variant of the adaptive laws (issue 9; common/math/ROBUST_LEARNING.md): all off
  // by default, so Section V runs as printed; hashed into the lineage only when changed.
  {
    std::vector<Entry> robust;
    robust.push_back(real(
        "law.robust.q_cutoff_hz", [](Experiment& x) -> double& { return x.law.adaptive.robust.q_cutoff_hz; }, 0,
        INFINITY, false, false, "Hz",
        "zero-phase low-pass Q of the learned profile along time between iterations; 0 = off"));
    robust.push_back(real(
        "law.robust.leakage", [](Experiment& x) -> double& { return x.law.adaptive.robust.leakage; }, 0, 1, false, true,
        "", "leakage per iteration: the learned profile decays by this fraction towards 0; 0 = off"));
    robust.push_back(real(
        "law.robust.dead_zone", [](Experiment& x) -> double& { return x.law.adaptive.robust.dead_zone; }, 0, INFINITY,
        false, false, "rad/s", "no learning from |s_phi| below this (the noise level); 0 = off"));
    robust.push_back(real(
        "law.robust.learn_after", [](Experiment& x) -> double& { return x.law.adaptive.robust.learn_after; }, 0,
        INFINITY, false, false, "s",
        "no learning before this time of each iteration (the initial transient); 0 = off"));
    robust.push_back(boolean(
        "law.robust.projection", [](Experiment& x) -> bool& { return x.law.adaptive.robust.projection; },
        "keep the learned parameters inside law.bounds after each update (not only before)"));
    for (auto& r : robust) {
      r.hashed_only_if_changed = true;
      s.push_back(std::move(r));
    }
  }
}

}  // namespace pam::config::schema_detail

// --- the config side of the law registry (law_config.hpp): one row per law of math::law_table()
namespace pam::config {

namespace {

using schema_detail::fail;
using schema_detail::fmt;

bool starts(const std::string& key, const char* prefix) { return key.rfind(prefix, 0) == 0; }

// The adaptive laws learn w, theta, rho and varrho of the filtering error s = lambda e1 + e2 in the
// layer mu, theta weighing the fuzzy sets; the robust variant filters the profile between
// iterations (its keys count only when changed). Not the gains, bounds or safeguard.
bool adaptive_lineage(const std::string& k) {
  return k == "law.lambda" || k == "law.mu" || starts(k, "law.fuzzy.") || starts(k, "law.robust.");
}
// Formerly every law key but pd-ilc's, the gains too: the keys there were then, by name, so that
// another law's keys added later do not change the former hash of the lineages stored under it.
bool adaptive_former(const std::string& k) {
  static const char* const keys[] = {"law.name",   "law.lambda", "law.mu",     "law.gamma1", "law.gamma2",
                                     "law.gamma3", "law.gamma4", "law.gamma5", "law.b_s",    "law.eta"};
  for (const char* key : keys)
    if (k == key) return true;
  return starts(k, "law.bounds.") || starts(k, "law.fuzzy.") || starts(k, "law.safeguard.") || starts(k, "law.robust.");
}
// The fuzzy sets (before the law is made: validate() then makes it for its width), the bounds of
// w and theta, and the robust variant's filter and start against the trial.
void adaptive_check(const Experiment& e) {
  const auto& a = e.law.adaptive;
  for (int i = 0; i < 2; ++i) {
    const auto& c = a.fuzzy[static_cast<std::size_t>(i)].centres;
    const std::string key = std::string("law.fuzzy.") + (i == 0 ? "x1" : "x2") + ".centres";
    if (c.empty() || c.size() > 64) fail(key, std::to_string(c.size()) + " centres", "needs 1 to 64 centres");
    for (std::size_t j = 1; j < c.size(); ++j)
      if (!(c[j] > c[j - 1])) fail(key, fmt(c[j]), "centres must be strictly increasing");
  }
  if (!(a.w_min < a.w_max)) fail("law.bounds.w_min", fmt(a.w_min), "must be below law.bounds.w_max = " + fmt(a.w_max));
  if (!(a.theta_min < a.theta_max))
    fail("law.bounds.theta_min", fmt(a.theta_min), "must be below law.bounds.theta_max = " + fmt(a.theta_max));
  const auto& r = a.robust;
  if (r.q_cutoff_hz > 0.0 && r.q_cutoff_hz >= 0.5 / e.trial.period)
    fail("law.robust.q_cutoff_hz", fmt(r.q_cutoff_hz),
         "must be below the Nyquist frequency 1/(2 trial.period) = " + fmt(0.5 / e.trial.period) + " Hz");
  if (r.learn_after >= e.trial.duration)
    fail("law.robust.learn_after", fmt(r.learn_after),
         "must be below trial.duration = " + fmt(e.trial.duration) + " s, or nothing is ever learned");
}
void adaptive_share(Experiment& e) {
  e.law.adaptive.period = e.trial.period;
  e.law.adaptive.u_o = e.plant.pam.u_o;
}

// pd-ilc learns a feed-forward: none of its keys changes what it holds (lambda and mu are its
// diagnostics' only). Formerly its gains and lambda and mu.
bool pd_lineage(const std::string&) { return false; }
bool pd_former(const std::string& k) { return starts(k, "law.pd_ilc.") || k == "law.lambda" || k == "law.mu"; }
void pd_share(Experiment& e) {
  e.law.pd_ilc.period = e.trial.period;
  e.law.pd_ilc.lambda = e.law.adaptive.lambda;
  e.law.pd_ilc.mu = e.law.adaptive.mu;
}

}  // namespace

const std::vector<LawConfig>& law_configs() {
  // kind, defines_lineage, in_former_hash, share, check
  static const std::vector<LawConfig> rows = {
      {math::LawKind::Blf, adaptive_lineage, adaptive_former, adaptive_share, adaptive_check},
      {math::LawKind::Unconstrained, adaptive_lineage, adaptive_former, adaptive_share, adaptive_check},
      {math::LawKind::FixedLayer, adaptive_lineage, adaptive_former, adaptive_share, adaptive_check},
      {math::LawKind::PdIlc, pd_lineage, pd_former, pd_share, nullptr},
  };
  return rows;
}

const LawConfig& law_config(math::LawKind kind) {
  for (const LawConfig& row : law_configs())
    if (row.kind == kind) return row;
  throw std::logic_error(std::string("law '") + math::law_name(kind) +
                         "' has no row in config's law table (law_configs() in common/config/keys_law.cpp)");
}

}  // namespace pam::config
