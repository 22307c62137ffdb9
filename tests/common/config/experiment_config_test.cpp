// The experiment schema: defaults, single-key overrides, YAML files, cross-key validation.
// (Over 15 KB: the schema's every key and cross-check, and every bad-input case, share one fixture.)
#include "config/experiment_config.hpp"
#include "config/law_config.hpp"
#include "math/law_factory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace pam::config {
namespace {

namespace fs = std::filesystem;

// A file under the test data directory, unique per test (ctest runs tests in parallel).
std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(PAM_TEST_DATA_DIR) / "config_test_files";
  fs::create_directories(dir);
  return (dir / name).string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

// what() of the ConfigError thrown by f, or "" if none was thrown.
template <typename F>
std::string config_error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentConfig, DefaultsValidate) {
  Experiment e;
  EXPECT_NO_THROW(validate(e));
}

TEST(ExperimentConfig, DefaultsAreSection5) {
  const Experiment e;
  EXPECT_EQ(e.reference.kind, "cosine");
  EXPECT_DOUBLE_EQ(e.reference.amplitude, 0.5);
  EXPECT_DOUBLE_EQ(e.reference.period, 5.0);
  EXPECT_DOUBLE_EQ(e.trial.duration, 7.0);
  EXPECT_EQ(e.law.kind, math::LawKind::Blf);
  EXPECT_DOUBLE_EQ(e.law.adaptive.lambda, 2.0);
  EXPECT_DOUBLE_EQ(e.law.adaptive.mu, 5.0);
  EXPECT_DOUBLE_EQ(e.law.adaptive.b_s, 0.25);
}

TEST(ExperimentConfig, SecurityIsOnByDefaultAndOutsideTheLineage) {
  Experiment e;
  EXPECT_TRUE(e.security.enabled);
  EXPECT_EQ(get_value(e, "security.enabled"), "true");
  const std::string before = lineage_identity(e);
  set_value(e, "security.enabled", "false");
  EXPECT_FALSE(e.security.enabled);
  EXPECT_EQ(get_value(e, "security.enabled"), "false");
  EXPECT_EQ(lineage_identity(e), before);  // turning security off does not start a new lineage
  EXPECT_THROW(set_value(e, "security.enabled", "yes"), ConfigError);
  EXPECT_THROW(get_value(e, "security.nope"), ConfigError);
  const std::string f = temp_path("security.yaml");
  write_file(f, "security:\n  enabled: false\n");
  EXPECT_FALSE(load_experiment(f, {}).security.enabled);
}

TEST(ExperimentConfig, SetValueParsesANumber) {
  Experiment e;
  set_value(e, "law.gamma1", "4.5");
  EXPECT_DOUBLE_EQ(e.law.adaptive.gamma1, 4.5);
  set_value(e, "trial.iterations", "3");
  EXPECT_EQ(e.trial.iterations, 3u);
  set_value(e, "law.name", "fixed-layer");
  EXPECT_EQ(e.law.kind, math::LawKind::FixedLayer);
  set_value(e, "law.safeguard.mode", "normalize");
  EXPECT_EQ(e.law.adaptive.safeguard, math::SafeguardMode::Normalize);
}

TEST(ExperimentConfig, OutOfRangeMessageNamesKeyValueAndRange) {
  Experiment e;
  try {
    set_value(e, "law.gamma1", "-1");
    FAIL() << "law.gamma1 = -1 was accepted";
  } catch (const ConfigError& ex) {
    const std::string m = ex.what();
    EXPECT_NE(m.find("law.gamma1"), std::string::npos) << m;
    EXPECT_NE(m.find("-1"), std::string::npos) << m;
    EXPECT_NE(m.find("> 0"), std::string::npos) << m;
    EXPECT_EQ(ex.key(), "law.gamma1");
  }
}

TEST(ExperimentConfig, ZeroIsOutsideAnOpenPositiveRange) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "law.lambda", "0"); });
  EXPECT_NE(m.find("law.lambda"), std::string::npos) << m;
  EXPECT_NE(m.find("> 0"), std::string::npos) << m;
}

TEST(ExperimentConfig, NonNumberIsRejectedAsNotAFiniteNumber) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "trial.period", "abc"); });
  EXPECT_NE(m.find("trial.period"), std::string::npos) << m;
  EXPECT_NE(m.find("abc"), std::string::npos) << m;
  EXPECT_NE(m.find("not a finite number"), std::string::npos) << m;
}

TEST(ExperimentConfig, TrailingGarbageAndInfinityAreNotNumbers) {
  Experiment e;
  EXPECT_NE(config_error_of([&] { set_value(e, "law.gamma2", "1.5x"); }).find("not a finite number"),
            std::string::npos);
  EXPECT_NE(config_error_of([&] { set_value(e, "law.gamma2", "inf"); }).find("not a finite number"), std::string::npos);
}

TEST(ExperimentConfig, FractionalIterationCountIsNotAWholeNumber) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "trial.iterations", "2.5"); });
  EXPECT_NE(m.find("trial.iterations"), std::string::npos) << m;
  EXPECT_NE(m.find("whole number"), std::string::npos) << m;
}

// memory.retention.*: the defaults (a 15-iteration blf run at 0.1 ms keeps its 2 latest:
// tests/README.md, "The store"), and values pam-memory must refuse, each error naming the key and what it accepts.
TEST(ExperimentConfig, RetentionHasBoundedDefaultsAndRefusesBadValuesByName) {
  const Experiment d = load_experiment_string("{}");
  EXPECT_EQ(d.retention.keep_latest, 2);
  EXPECT_EQ(d.retention.keep_every, 0);
  EXPECT_EQ(d.retention.max_mb, 48);
  const Experiment y =
      load_experiment_string("memory:\n  retention:\n    keep_latest: 3\n    keep_every: 5\n    max_mb: 100\n");
  EXPECT_EQ(y.retention.keep_latest, 3);
  EXPECT_EQ(y.retention.keep_every, 5);
  EXPECT_EQ(y.retention.max_mb, 100);
  Experiment e;
  std::string m = config_error_of([&] { set_value(e, "memory.retention.keep_latest", "1"); });
  EXPECT_NE(m.find("memory.retention.keep_latest"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range; accepted: [2, 1000000]"), std::string::npos) << m;
  m = config_error_of([&] { set_value(e, "memory.retention.keep_latest", "0"); });
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  m = config_error_of([&] { set_value(e, "memory.retention.max_mb", "-5"); });
  EXPECT_NE(m.find("memory.retention.max_mb"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range; accepted: [0, 1000000] MB"), std::string::npos) << m;
  m = config_error_of([&] { set_value(e, "memory.retention.keep_every", "2.5"); });
  EXPECT_NE(m.find("memory.retention.keep_every"), std::string::npos) << m;
  EXPECT_NE(m.find("whole number"), std::string::npos) << m;
  m = config_error_of([] { load_experiment_string("memory:\n  retention:\n    keep_last: 3\n"); });
  EXPECT_NE(m.find("unknown key 'memory.retention.keep_last'"), std::string::npos) << m;
  EXPECT_EQ(e.retention.keep_latest, 2) << "a refused value changes nothing";
}

TEST(ExperimentConfig, UnknownLawNameListsTheAcceptedNames) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "law.name", "foo"); });
  EXPECT_NE(m.find("law.name"), std::string::npos) << m;
  EXPECT_NE(m.find("foo"), std::string::npos) << m;
  EXPECT_NE(m.find("blf"), std::string::npos) << m;
  EXPECT_NE(m.find("pd-ilc"), std::string::npos) << m;
}

TEST(ExperimentConfig, SetValueRejectsAnUnknownKey) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "law.gama1", "3"); });
  EXPECT_NE(m.find("unknown key 'law.gama1'"), std::string::npos) << m;
}

TEST(ExperimentConfig, UnknownKeyInYamlIsNamedWithItsSection) {
  const std::string m = config_error_of([] { load_experiment_string("law:\n  gama1: 3\n"); });
  EXPECT_NE(m.find("unknown key 'law.gama1'"), std::string::npos) << m;
}

// Issue 29: an error in a file names the file and the line of the key (1-based), at any depth; a
// value given by --set has no line and gets none.
TEST(ExperimentConfig, AnErrorInAFileNamesTheFileAndTheLineOfItsKey) {
  const std::string f = temp_path("lines.yaml");
  write_file(f, "# a comment\ntrial:\n  duration: 1\n  period: [1, 2]\n");
  std::string m = config_error_of([&] { load_experiment(f, {}); });
  EXPECT_NE(m.find("trial.period = '[1, 2]': expected a number"), std::string::npos) << m;
  EXPECT_NE(m.find("(in " + f + ", line 4)"), std::string::npos) << m;
  write_file(f, "law:\n  name: blf\n  safeguard:\n    mode: cap\n    kappa: -1\n");
  m = config_error_of([&] { load_experiment(f, {}); });
  EXPECT_NE(m.find("law.safeguard.kappa = '-1'"), std::string::npos) << m;
  EXPECT_NE(m.find("(in " + f + ", line 5)"), std::string::npos) << m;
  EXPECT_EQ(m.find("line 3"), std::string::npos) << m;  // the innermost key's line only
  write_file(f, "trial:\n  duration: 1\nbogus: 3\n");
  m = config_error_of([&] { load_experiment(f, {}); });
  EXPECT_NE(m.find("unknown key 'bogus'"), std::string::npos) << m;
  EXPECT_NE(m.find("line 3)"), std::string::npos) << m;
  m = config_error_of([] { load_experiment_string("law:\n  gama1: 3\n"); });
  EXPECT_NE(m.find("(in the experiment, line 2)"), std::string::npos) << m;
  m = config_error_of([] { load_experiment("", {"law.gamma1=-1"}); });
  EXPECT_NE(m.find("law.gamma1"), std::string::npos) << m;
  EXPECT_EQ(m.find("line"), std::string::npos) << m;
}

TEST(ExperimentConfig, YamlStringSetsNestedKeys) {
  const Experiment e = load_experiment_string(
      "trial:\n  duration: 1.5\n  iterations: 4\nlaw:\n  gamma1: 3\n  bounds:\n    w_max: 8\n"
      "  fuzzy:\n    x1:\n      centres: [-1, 0, 1]\n");
  EXPECT_DOUBLE_EQ(e.trial.duration, 1.5);
  EXPECT_EQ(e.trial.iterations, 4u);
  EXPECT_DOUBLE_EQ(e.law.adaptive.gamma1, 3.0);
  EXPECT_DOUBLE_EQ(e.law.adaptive.w_max, 8.0);
  EXPECT_EQ(e.law.adaptive.fuzzy[0].centres, (std::vector<double>{-1.0, 0.0, 1.0}));
}

TEST(ExperimentConfig, YamlValueOutOfRangeNamesTheKey) {
  try {
    load_experiment_string("law:\n  gamma3: -2\n");
    FAIL() << "accepted";
  } catch (const ConfigError& ex) {
    EXPECT_EQ(ex.key(), "law.gamma3");
    EXPECT_NE(std::string(ex.what()).find("-2"), std::string::npos);
  }
}

TEST(ExperimentConfig, DurationNotAMultipleOfThePeriodFailsValidation) {
  Experiment e;
  set_value(e, "trial.duration", "0.5003");  // 2501.5 periods of 2e-4
  set_value(e, "trial.period", "2e-4");
  try {
    validate(e);
    FAIL() << "accepted";
  } catch (const ConfigError& ex) {
    EXPECT_EQ(ex.key(), "trial.duration");
    EXPECT_NE(std::string(ex.what()).find("trial.duration"), std::string::npos);
  }
}

TEST(ExperimentConfig, WMinNotBelowWMaxFailsValidation) {
  Experiment e;
  set_value(e, "law.bounds.w_min", "5");
  set_value(e, "law.bounds.w_max", "5");
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("law.bounds.w_min"), std::string::npos) << m;
}

TEST(ExperimentConfig, ThetaMinNotBelowThetaMaxFailsValidation) {
  Experiment e;
  set_value(e, "law.bounds.theta_min", "2");
  set_value(e, "law.bounds.theta_max", "1");
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("law.bounds.theta_min"), std::string::npos) << m;
}

TEST(ExperimentConfig, VMinNotBelowVMaxFailsValidation) {
  Experiment e;
  set_value(e, "valves.v_min", "10");
  set_value(e, "valves.v_max", "0");
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("valves.v_min"), std::string::npos) << m;
}

TEST(ExperimentConfig, PreloadOutsideTheValveRangeFailsValidation) {
  Experiment e;
  set_value(e, "valves.u_o", "11");  // v_max = 10
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("valves.u_o"), std::string::npos) << m;
  EXPECT_NE(m.find("11"), std::string::npos) << m;
}

TEST(ExperimentConfig, KappaOfTwoIsRejected) {
  Experiment e;
  const std::string m = config_error_of([&] { set_value(e, "law.safeguard.kappa", "2"); });
  EXPECT_NE(m.find("law.safeguard.kappa"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 2)"), std::string::npos) << m;
  EXPECT_NO_THROW(set_value(e, "law.safeguard.kappa", "1.9"));
}

TEST(ExperimentConfig, FuzzyCentresNotIncreasingFailValidation) {
  Experiment e = load_experiment_string("law:\n  fuzzy:\n    x2:\n      centres: [0, 1, 1]\n");
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("law.fuzzy.x2.centres"), std::string::npos) << m;
}

TEST(ExperimentConfig, FuzzyCentresMustBeAList) {
  const std::string m = config_error_of([] { load_experiment_string("law:\n  fuzzy:\n    x1:\n      centres: 3\n"); });
  EXPECT_NE(m.find("law.fuzzy.x1.centres"), std::string::npos) << m;
}

TEST(ExperimentConfig, CsvReferenceWithoutFileFailsValidation) {
  Experiment e;
  set_value(e, "reference.kind", "csv");
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("reference.file"), std::string::npos) << m;
}

TEST(ExperimentConfig, YamlFileOverridesOnlyTheGivenKeys) {
  const std::string path = temp_path("overrides.yaml");
  write_file(path, "rig: bench_2\ntrial:\n  duration: 2\n  seed: 17\nlaw:\n  name: unconstrained\n  gamma2: 0.5\n");
  Experiment e = load_experiment_file(path);
  EXPECT_EQ(e.rig, "bench_2");
  EXPECT_DOUBLE_EQ(e.trial.duration, 2.0);
  EXPECT_EQ(e.trial.seed, 17u);
  EXPECT_EQ(e.law.kind, math::LawKind::Unconstrained);
  EXPECT_DOUBLE_EQ(e.law.adaptive.gamma2, 0.5);
  EXPECT_DOUBLE_EQ(e.law.adaptive.gamma1, Experiment{}.law.adaptive.gamma1);  // untouched
  EXPECT_NO_THROW(validate(e));
  fs::remove(path);
}

TEST(ExperimentConfig, MissingFileIsAConfigError) {
  const std::string m = config_error_of([] { load_experiment_file(temp_path("does_not_exist.yaml")); });
  EXPECT_NE(m.find("does_not_exist.yaml"), std::string::npos) << m;
}

TEST(ExperimentConfig, CsvReferenceFileIsRelativeToTheExperimentFile) {
  const std::string csv = temp_path("relative_ref.csv");
  write_file(csv, "time,angle\n0,0\n0.5,0.1\n1,0.2\n");
  const std::string yaml = temp_path("relative_ref.yaml");
  write_file(yaml, "trial:\n  duration: 1\n  period: 0.001\nreference:\n  kind: csv\n  file: relative_ref.csv\n");
  Experiment e = load_experiment_file(yaml);
  EXPECT_EQ(e.reference.file, csv);
  ASSERT_NO_THROW(validate(e));
  const auto ref = make_reference(e);
  EXPECT_NEAR(ref->at(0.25).x1d, 0.05, 1e-12);  // halfway between 0 and 0.1
  fs::remove(csv);
  fs::remove(yaml);
}

TEST(ExperimentConfig, CsvReferenceTooShortForTheTrialFailsValidation) {
  const std::string csv = temp_path("short_ref.csv");
  write_file(csv, "time,angle\n0,0\n0.5,0.1\n");
  Experiment e;
  set_value(e, "trial.duration", "1");
  set_value(e, "reference.kind", "csv");
  set_value(e, "reference.file", csv);
  const std::string m = config_error_of([&] { validate(e); });
  EXPECT_NE(m.find("reference.file"), std::string::npos) << m;
  fs::remove(csv);
}

TEST(ExperimentConfig, ValidatePropagatesThePeriodIntoTheLaws) {
  Experiment e;
  set_value(e, "trial.period", "0.001");
  set_value(e, "trial.duration", "1");
  set_value(e, "valves.u_o", "3");
  set_value(e, "law.lambda", "1.5");
  set_value(e, "law.mu", "4");
  validate(e);
  EXPECT_DOUBLE_EQ(e.law.adaptive.period, 0.001);
  EXPECT_DOUBLE_EQ(e.law.pd_ilc.period, 0.001);
  EXPECT_DOUBLE_EQ(e.law.adaptive.u_o, 3.0);
  EXPECT_DOUBLE_EQ(e.law.pd_ilc.lambda, 1.5);
  EXPECT_DOUBLE_EQ(e.law.pd_ilc.mu, 4.0);
}

TEST(ExperimentConfig, MetricsFollowTheLawBarrierAndDecay) {
  Experiment e;
  set_value(e, "law.b_s", "0.3");
  set_value(e, "law.mu", "4");
  set_value(e, "metrics.settle_time", "1.5");
  const math::MetricsParams m = e.metrics_params();
  EXPECT_DOUBLE_EQ(m.b_s, 0.3);
  EXPECT_DOUBLE_EQ(m.mu, 4.0);
  EXPECT_DOUBLE_EQ(m.settle_time, 1.5);
}

TEST(ExperimentConfig, DefaultYamlRoundTripsAndValidates) {
  const std::string yaml = default_experiment_yaml();
  EXPECT_NE(yaml.find("gamma1:"), std::string::npos);
  Experiment e = load_experiment_string(yaml);
  EXPECT_NO_THROW(validate(e));
  const Experiment d;
  EXPECT_EQ(e.rig, d.rig);
  EXPECT_DOUBLE_EQ(e.trial.duration, d.trial.duration);
  EXPECT_DOUBLE_EQ(e.trial.period, d.trial.period);
  EXPECT_EQ(e.trial.iterations, d.trial.iterations);
  EXPECT_EQ(e.law.kind, d.law.kind);
  EXPECT_DOUBLE_EQ(e.law.adaptive.gamma1, d.law.adaptive.gamma1);
  EXPECT_DOUBLE_EQ(e.law.adaptive.w_max, d.law.adaptive.w_max);
  EXPECT_EQ(e.law.adaptive.fuzzy[1].centres, d.law.adaptive.fuzzy[1].centres);
  EXPECT_EQ(e.law.adaptive.safeguard, d.law.adaptive.safeguard);
  EXPECT_DOUBLE_EQ(e.plant.pam.J, d.plant.pam.J);
  EXPECT_DOUBLE_EQ(e.plant.valves.v_max, d.plant.valves.v_max);
}

TEST(ExperimentSchema, ListsEveryKeyOnceWithARange) {
  const auto schema = experiment_schema();
  ASSERT_FALSE(schema.empty());
  bool has_gamma1 = false;
  for (std::size_t i = 0; i < schema.size(); ++i) {
    EXPECT_FALSE(schema[i].range.empty()) << schema[i].key;
    for (std::size_t j = i + 1; j < schema.size(); ++j) EXPECT_NE(schema[i].key, schema[j].key);
    if (schema[i].key == "law.gamma1") {
      has_gamma1 = true;
      EXPECT_EQ(schema[i].range, "> 0");
    }
  }
  EXPECT_TRUE(has_gamma1);
}

TEST(MakeReference, CosineFromTheExperiment) {
  Experiment e;
  set_value(e, "reference.amplitude", "0.3");
  set_value(e, "reference.period", "4");
  const auto r = make_reference(e);
  // 0.3 cos(2 pi * 1 / 4) = 0.3 cos(pi / 2) = 0
  EXPECT_NEAR(r->at(1.0).x1d, 0.0, 1e-12);
  EXPECT_NEAR(r->at(0.0).x1d, 0.3, 1e-12);
}

}  // namespace
}  // namespace pam::config

namespace pam::config {
namespace {

// The lineage hash of each law at the defaults, as computed before the robust keys (law.robust.*)
// existed: keys added later must not change it, or every profile already stored is orphaned.
TEST(LawConfigHash, UnchangedByKeysAddedAtTheirDefaults) {
  const std::pair<const char*, const char*> pinned[] = {{"blf", "48e99030f44b1fdc"},
                                                        {"unconstrained", "8cd760e85f9ee29d"},
                                                        {"fixed-layer", "b61ffb19e19ea0a2"},
                                                        {"pd-ilc", "f3a005c92245f709"}};
  for (const auto& [law, hash] : pinned)
    EXPECT_EQ(law_config_hash(load_experiment("", {std::string("law.name=") + law})), hash) << law;
  EXPECT_EQ(law_config_hash(load_experiment("", {"trial.period=0.001", "law.safeguard.mode=cap"})), "dea6ead670337fbb");
  // Written out at their defaults, the robust keys change nothing either.
  EXPECT_EQ(
      law_config_hash(load_experiment("", {"law.robust.q_cutoff_hz=0", "law.robust.leakage=0", "law.robust.dead_zone=0",
                                           "law.robust.learn_after=0", "law.robust.projection=false"})),
      "48e99030f44b1fdc");
}

TEST(LawConfigHash, EachNonDefaultRobustKeyStartsANewLineage) {
  const std::string base = law_config_hash(load_experiment("", {}));
  std::vector<std::string> seen = {base};
  for (const char* kv : {"law.robust.q_cutoff_hz=10", "law.robust.leakage=0.001", "law.robust.dead_zone=0.002",
                         "law.robust.learn_after=0.05", "law.robust.projection=true"}) {
    const std::string h = law_config_hash(load_experiment("", {kv}));
    EXPECT_EQ(std::count(seen.begin(), seen.end(), h), 0) << kv;
    seen.push_back(h);
  }
  // pd-ilc does not use them: its lineage ignores them.
  EXPECT_EQ(law_config_hash(load_experiment("", {"law.name=pd-ilc", "law.robust.q_cutoff_hz=10"})), "f3a005c92245f709");
}

TEST(LineageIdentity, GainsBoundsAndTheSafeguardDoNotChangeIt) {
  const std::string base = lineage_identity(load_experiment("", {}));
  for (const char* kv :
       {"law.gamma1=4", "law.gamma2=2", "law.gamma5=0.02", "law.b_s=0.3", "law.bounds.w_max=10",
        "law.safeguard.mode=cap", "law.safeguard.kappa=0.3", "law.robust.q_cutoff_hz=0", "law.robust.projection=false",
        "trial.iterations=99", "trial.seed=5", "rig=other", "plant.disturbance.c4=0.4", "plant.clock=realtime"})
    EXPECT_EQ(lineage_identity(load_experiment("", {kv})), base) << kv;
}

TEST(LineageIdentity, WhatAProfileMeansChangesIt) {
  const std::string base = lineage_identity(load_experiment("", {}));
  std::vector<std::string> seen = {base};
  for (const char* kv : {"law.name=unconstrained", "law.lambda=3", "law.mu=4", "law.fuzzy.x1.width=0.5",
                         "trial.period=0.001", "trial.duration=5", "reference.amplitude=0.3", "valves.u_o=3",
                         "valves.alpha_u=0.5", "law.robust.q_cutoff_hz=10", "law.robust.leakage=0.001"}) {
    const std::string h = lineage_identity(load_experiment("", {kv}));
    EXPECT_EQ(std::count(seen.begin(), seen.end(), h), 0) << kv;
    seen.push_back(h);
  }
  // pd-ilc learns a feed-forward: lambda and mu (its diagnostics) do not change what it holds.
  const std::string pd = lineage_identity(load_experiment("", {"law.name=pd-ilc"}));
  EXPECT_EQ(lineage_identity(load_experiment(
                "", {"law.name=pd-ilc", "law.lambda=3", "law.pd_ilc.kp=2", "law.robust.q_cutoff_hz=10"})),
            pd);
  // The former hash differs from the identity (a lineage is found under either, see pam-memory).
  EXPECT_NE(law_config_hash(load_experiment("", {})), base);
}

TEST(RobustKeys, RangesAndCrossChecksAreEnforced) {
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.robust.leakage=1"}); }).find("law.robust.leakage"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.robust.q_cutoff_hz=-1"}); }).find("out of range"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.robust.projection=yes"}); }).find("one of false, true"),
            std::string::npos);
  // Q at or above Nyquist (5 kHz at 0.1 ms) would not be a low-pass.
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.robust.q_cutoff_hz=5000"}); }).find("Nyquist"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.robust.learn_after=7"}); }).find("trial.duration"),
            std::string::npos);
  const Experiment e = load_experiment("", {"law.robust.q_cutoff_hz=10", "law.robust.projection=true"});
  EXPECT_EQ(e.law.adaptive.robust.q_cutoff_hz, 10.0);
  EXPECT_TRUE(e.law.adaptive.robust.projection);
}

TEST(ExperimentYaml, PrintsTheGivenValuesAndLoadsBackToThem) {
  const Experiment e =
      load_experiment("", {"trial.period=0.001", "law.robust.q_cutoff_hz=10", "law.safeguard.mode=cap", "rig=bench_2"});
  const std::string yaml = experiment_yaml(e);
  EXPECT_NE(yaml.find("q_cutoff_hz: 10  #"), std::string::npos);
  EXPECT_NE(yaml.find("period: 0.001  #"), std::string::npos);
  EXPECT_NE(yaml.find("mode: cap  #"), std::string::npos);
  Experiment back = load_experiment_string(yaml);
  validate(back);
  EXPECT_EQ(law_config_hash(back), law_config_hash(e));
  EXPECT_EQ(back.rig, "bench_2");
}

}  // namespace
}  // namespace pam::config

// The law registry's config side (law_config.hpp, the rows in keys_law.cpp): what each law's
// lineage is made of, pinned as lineage.cpp computed it before the registry (commit 2e0ccd4).
namespace pam::config {
namespace {

TEST(LineageIdentity, PinnedPerLawAsBeforeTheRegistry) {
  const std::pair<std::vector<std::string>, const char*> pinned[] = {
      {{"law.name=blf"}, "c1b878060e4f7da6"},
      {{"law.name=unconstrained"}, "96b9e17b09acdb01"},
      {{"law.name=fixed-layer"}, "54fcfc64c7c661b4"},
      {{"law.name=pd-ilc"}, "88746900a0f3a3e1"},
      {{"law.name=blf", "law.robust.q_cutoff_hz=10", "law.fuzzy.x2.width=0.7", "reference.amplitude=0.4"},
       "57ff23adcd5b71b8"},
      {{"law.name=pd-ilc", "law.robust.q_cutoff_hz=10", "law.lambda=3", "trial.period=0.001"}, "5cfc8f4d7c7a2699"},
      {{"law.name=fixed-layer", "law.mu=4", "valves.alpha_u=0.5", "law.eta=0.3"}, "257df265d3b899b7"},
  };
  for (const auto& [overrides, hash] : pinned) {
    std::string what;
    for (const auto& o : overrides) what += o + " ";
    EXPECT_EQ(lineage_identity(load_experiment("", overrides)), hash) << what;
  }
}

TEST(LawConfigHash, PinnedPerLawWithChangedKeysAsBeforeTheRegistry) {
  const std::pair<std::vector<std::string>, const char*> pinned[] = {
      {{"law.name=unconstrained", "law.pd_ilc.kp=2", "law.gamma2=2"}, "b76cfbb5207cbecc"},
      {{"law.name=pd-ilc", "law.pd_ilc.kp=2", "law.gamma2=2", "law.mu=4"}, "e5a1d5e47cfcea2f"},
      {{"law.name=fixed-layer", "law.robust.leakage=0.001", "law.eta=0.3"}, "d70ff0366a2ccd49"},
  };
  for (const auto& [overrides, hash] : pinned) {
    std::string what;
    for (const auto& o : overrides) what += o + " ";
    EXPECT_EQ(law_config_hash(load_experiment("", overrides)), hash) << what;
  }
}

TEST(LawConfigTable, EveryLawOfTheMathRegistryHasOneRowInItsOrder) {
  const std::vector<LawConfig>& rows = law_configs();
  ASSERT_EQ(rows.size(), math::law_table().size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].kind, math::law_table()[i].kind) << math::law_table()[i].name;
    EXPECT_EQ(&law_config(math::law_table()[i].kind), &rows[i]) << math::law_table()[i].name;
    EXPECT_NE(rows[i].defines_lineage, nullptr) << math::law_table()[i].name;
  }
  EXPECT_THROW(law_config(static_cast<math::LawKind>(99)), std::logic_error);
}

TEST(LawConfigTable, LawNameAcceptsTheRegistrysNamesAndDescribesEachLaw) {
  for (const auto& p : experiment_schema()) {
    if (p.key != "law.name") continue;
    // Each row's name and summary, in order: as the description read before the registry, then any law added.
    EXPECT_EQ(p.description.rfind("blf (22)-(28), unconstrained (59)-(65), fixed-layer (66)-(72), pd-ilc baseline", 0),
              0u)
        << p.description;
    for (const math::LawEntry& row : math::law_table())
      EXPECT_NE(p.description.find(std::string(row.name) + " " + row.summary), std::string::npos) << row.name;
    for (const auto& name : math::law_names()) EXPECT_NE(p.range.find(name), std::string::npos) << p.range;
  }
  for (const math::LawEntry& row : math::law_table()) {
    Experiment e;
    set_value(e, "law.name", row.name);
    EXPECT_EQ(e.law.kind, row.kind) << row.name;
    // Every law's experiment validates, and its identities are its own.
    EXPECT_NO_THROW(validate(e)) << row.name;
  }
}

TEST(LawConfigTable, OnlyTheRowsKeysAndTheCommonOnesChangeALawsIdentity) {
  // For every law and every law.* key: changing the key changes the identity exactly when the
  // law's row says it defines the lineage.
  const std::pair<const char*, const char*> changed[] = {{"law.lambda", "3"},
                                                         {"law.mu", "4"},
                                                         {"law.gamma1", "4"},
                                                         {"law.b_s", "0.3"},
                                                         {"law.eta", "0.2"},
                                                         {"law.fuzzy.x1.width", "0.5"},
                                                         {"law.bounds.w_max", "9"},
                                                         {"law.safeguard.mode", "cap"},
                                                         {"law.pd_ilc.kp", "2"},
                                                         {"law.pd_ilc.q_cutoff_hz", "2"},
                                                         {"law.robust.leakage", "0.001"}};
  for (const math::LawEntry& row : math::law_table()) {
    const std::string name = std::string("law.name=") + row.name;
    const std::string base = lineage_identity(load_experiment("", {name}));
    for (const auto& [key, value] : changed) {
      const bool defines = law_config(row.kind).defines_lineage(key);
      const std::string h = lineage_identity(load_experiment("", {name, std::string(key) + "=" + value}));
      EXPECT_EQ(h != base, defines) << row.name << " " << key;
    }
  }
}

// Bad input (issue 11, item 4): a map, a list or nothing where a value is expected, a key that is
// not a name, a YAML syntax error, an empty file, a list at the top level, a folder or an endless
// file: each a ConfigError naming the key, what it expects and what it found, never an abort.
struct BadYaml {
  const char* yaml;
  const char* key;                 // ConfigError::key()
  std::vector<const char*> words;  // in what()
};

TEST(ConfigBadInput, EveryWrongTypeIsAConfigErrorNamingKeyExpectedAndFound) {
  const BadYaml cases[] = {
      {"trial: {duration: [1,2]}", "trial.duration", {"trial.duration", "expected a number (> 0)", "found a list"}},
      {"law: {gamma1: {a: 1}}", "law.gamma1", {"law.gamma1", "expected a number (> 0)", "found a map"}},
      {"trial: {iterations: [3]}", "trial.iterations", {"trial.iterations", "expected a whole number", "found a list"}},
      {"law: {name: [blf]}", "law.name", {"law.name", "expected a text (one of blf", "found a list"}},
      {"rig: ~", "rig", {"rig", "expected a text", "found nothing (null)"}},
      {"law: {fuzzy: {x1: {centres: {a: 1}}}}",
       "law.fuzzy.x1.centres",
       {"law.fuzzy.x1.centres", "expected a list of numbers", "found a map"}},
      {"law: {fuzzy: {x1: {centres: [[1], 2]}}}",
       "law.fuzzy.x1.centres",
       {"law.fuzzy.x1.centres", "expected a list of numbers", "found a list ([1]) in it"}},
      {"trial: [1, 2]", "trial", {"trial", "expected a section", "found a list"}},
      {"trial: 5", "trial", {"trial", "expected a section", "found a single value"}},
      {"law: {fuzzy: 3}", "law.fuzzy", {"law.fuzzy", "expected a section", "found a single value"}},
      {"{[1]: 2}", "", {"a key in the top level is a list", "expected a name"}},
      {"law: {{a: 1}: 2}", "law", {"a key in 'law' is a map of keys"}},
      {"law: {gamma1: 2, gamma1: 3}", "law.gamma1", {"'law.gamma1' is given twice"}},
      {"trial: {duration: &x [*x]}", "trial.duration", {"trial.duration", "found a list"}},
      {"[1, 2]", "", {"not a YAML mapping of keys", "found a list", "at the top level"}},
      {"just text", "", {"not a YAML mapping of keys", "found a single value"}},
      {"trial: {duration: 1", "", {"not valid YAML", "line"}},
      {"", "", {"is empty (no keys)"}},
      {"# nothing but a comment\n", "", {"is empty (no keys)"}},
  };
  for (const auto& c : cases) {
    try {
      load_experiment_string(c.yaml);
      ADD_FAILURE() << "accepted: " << c.yaml;
    } catch (const ConfigError& ex) {
      const std::string m = ex.what();
      EXPECT_EQ(ex.key(), c.key) << c.yaml << " -> " << m;
      EXPECT_EQ(m.rfind("config: ", 0), 0u) << m;
      for (const char* w : c.words)
        EXPECT_NE(m.find(w), std::string::npos) << c.yaml << " -> " << m << "\n  lacks: " << w;
      EXPECT_LT(m.size(), 400u) << "a message of one line, not the document: " << m;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << c.yaml << ": not a ConfigError: " << ex.what();
    }
  }
}

TEST(ConfigBadInput, ASectionWithNothingInItIsNoKeys) {
  EXPECT_NO_THROW(load_experiment_string("trial:\nlaw:\n  gamma1: 3\n"));
  EXPECT_NO_THROW(load_experiment_string("{}"));
}

TEST(ConfigBadInput, DeepNestingIsAConfigError) {
  const std::string deep = "trial: {duration: " + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_NE(config_error_of([&] { load_experiment_string(deep); }), "");
}

TEST(ConfigBadInput, AFolderADeviceAnEmptyAndAnOversizedFileAreConfigErrors) {
  EXPECT_NE(config_error_of([] { load_experiment_file(PAM_TEST_DATA_DIR); }).find("is not a regular file"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment_file("/dev/zero"); }).find("is not a regular file"),
            std::string::npos);
  const std::string empty = temp_path("empty.yaml");
  write_file(empty, "");
  EXPECT_NE(config_error_of([&] { load_experiment_file(empty); }).find("empty.yaml is empty (no keys)"),
            std::string::npos);
  const std::string big = temp_path("big.yaml");
  write_file(big, "# " + std::string(kMaxExperimentFileBytes, 'x') + "\n");
  EXPECT_NE(config_error_of([&] { load_experiment_file(big); }).find("an experiment file is at most 1048576 bytes"),
            std::string::npos);
  fs::remove(empty);
  fs::remove(big);
}

TEST(ConfigBadInput, SetOfASectionOrAnUnknownKeyOrWithoutEqualsIsAConfigError) {
  EXPECT_NE(config_error_of([] { load_experiment("", {"trial=5"}); }).find("'trial' is a section, not a key"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"law.gama1=3"}); }).find("unknown key 'law.gama1'"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"trial.iterations"}); }).find("--set expects key=value"),
            std::string::npos);
  EXPECT_NE(config_error_of([] { load_experiment("", {"=3"}); }).find("--set expects key=value"), std::string::npos);
}

// Absurd sizes: refused at validation with the estimate and the limit, before anything allocates.
TEST(ConfigBadInput, AnAbsurdDurationIsRefusedWithTheEstimateAndTheLimit) {
  for (const char* d : {"1e12", "1e300"}) {
    try {
      load_experiment("", {std::string("trial.duration=") + d});
      ADD_FAILURE() << d << " accepted";
    } catch (const ConfigError& ex) {
      const std::string m = ex.what();
      EXPECT_EQ(ex.key(), "trial.duration");
      EXPECT_NE(m.find("above the most an iteration may have, 4294967296"), std::string::npos) << m;
      EXPECT_NE(m.find("the experiment would need about"), std::string::npos) << m;
      EXPECT_NE(m.find("and the limit is"), std::string::npos) << m;
      EXPECT_NE(m.find("half of this machine's"), std::string::npos) << m;
    }
  }
  // Within the sample count but beyond memory: 1e9 samples x 55 values x 8 bytes x 6 = 2.4 TiB.
  const std::string m = config_error_of([] { load_experiment("", {"trial.duration=1e5"}); });
  EXPECT_NE(m.find("too big: the experiment would need about 2.4 TiB of memory (a profile of 1000000000 samples x 55 "
                   "values = 409.8 GiB"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("shorten trial.duration"), std::string::npos) << m;
}

TEST(ConfigBadInput, ARigNameOfMoreThan64CharactersIsRefused) {
  const std::string m = config_error_of([] { load_experiment("", {"rig=" + std::string(65, 'r')}); });
  EXPECT_NE(m.find("rig = 'rrrrrrrrrrrrrrrrrrrr...': at most 64 characters"), std::string::npos) << m;
  EXPECT_NO_THROW(load_experiment("", {"rig=" + std::string(64, 'r')}));
}

TEST(ConfigBadInput, ARigNameIsLettersDigitsAndUnderscoresOnly) {
  EXPECT_EQ(Experiment{}.rig, "sim_rig");
  EXPECT_NO_THROW(load_experiment("", {"rig=Bench_2"}));
  for (const std::string bad : {"sim-rig", "a b", "r/x", "rig.1", "é"}) {
    const std::string m = config_error_of([&] { load_experiment("", {"rig=" + bad}); });
    EXPECT_NE(m.find("rig = '" + bad + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("letters, digits and '_'"), std::string::npos) << m;
  }
  const std::string m = config_error_of([] { load_experiment("", {"rig=my-rig"}); });
  EXPECT_NE(m.find("e.g. 'my_rig' (a lineage learned under 'my-rig' is found under the new name)"), std::string::npos)
      << m;
  EXPECT_NE(m.find("Cyclone DDS"), std::string::npos) << m;
}

TEST(ConfigBadInput, TheMemoryEstimateCountsTheBuffersOfEachProgram) {
  const Experiment e = load_experiment("", {});
  const MemoryEstimate m = memory_estimate(e);
  EXPECT_EQ(m.samples, 70000u);
  EXPECT_EQ(m.width, 4 + 49 + 2);
  EXPECT_DOUBLE_EQ(m.profile_bytes, 70000.0 * 55 * 8);
  const double rows = 15.0 * kRowBytes;  // 15 iterations
  EXPECT_DOUBLE_EQ(m.controller_bytes, 3 * m.profile_bytes + rows);
  EXPECT_DOUBLE_EQ(m.memory_bytes, 3 * m.profile_bytes);
  EXPECT_DOUBLE_EQ(m.sim_bytes, 2 * m.profile_bytes + 2 * rows);
  EXPECT_DOUBLE_EQ(m.total_bytes, 6 * m.profile_bytes + 3 * rows);
  EXPECT_GT(m.limit_bytes, m.total_bytes);
  EXPECT_NE(m.text().find("a profile of 70000 samples x 55 values = 29.4 MiB; pam-controller ~88.1 MiB"),
            std::string::npos)
      << m.text();
  EXPECT_EQ(format_bytes(512), "512 bytes");
  EXPECT_EQ(format_bytes(1536.0 * 1024 * 1024), "1.5 GiB");
}

}  // namespace
}  // namespace pam::config
