// pam-sim end to end: the binary, its files and its exit codes; and the option parsing.
#include "services/sim/sim_cli.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "io/run_files.hpp"
#include "math/law_factory.hpp"

namespace pam::services {
namespace {

namespace fs = std::filesystem;

const char* const kSummaryHeader =
    "iteration,J,constraint_ok,theorem_bound_ok,max_abs_e1,max_abs_e1_after_2s,rms_e1,max_abs_u,rms_u,"
    "valve_clipped_samples";
const char* const kTraceHeader = "t,x1,x2,x1d,x2d,e1,e2,s,s_phi,u1,u2,u,u_l,u_r";

// A fresh folder per test (ctest runs the tests of this program in parallel).
class PamSim : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(PAM_TEST_DATA_DIR) / (std::string("sim_app_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs pam-sim with args; stdout and stderr go to files in the folder. Returns the exit code.
  int run(const std::string& args) {
    const std::string cmd =
        std::string("'") + PAM_SIM_BINARY + "' " + args + " >'" + out_path() + "' 2>'" + err_path() + "'";
    const int status = std::system(cmd.c_str());
    if (status == -1 || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
  }
  std::string out_dir() const { return (dir_ / "out").string(); }
  std::string out_path() const { return (dir_ / "stdout.txt").string(); }
  std::string err_path() const { return (dir_ / "stderr.txt").string(); }

  fs::path dir_;
};

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

TEST_F(PamSim, TwoIterationsWriteTheSummaryAndTraces) {
  // Period and trace period pinned: one trace row per sample at 0.2 ms.
  ASSERT_EQ(
      run("--iterations 2 --set trial.duration=0.5 --period 2e-4 --trace-period 0 --quiet --out '" + out_dir() + "'"),
      0)
      << read_all(err_path());
  const std::vector<std::string> summary = read_lines(out_dir() + "/summary.csv");
  ASSERT_EQ(summary.size(), 3u);
  EXPECT_EQ(summary[0], kSummaryHeader);
  for (std::size_t i = 1; i < 3; ++i) {
    const std::vector<std::string> c = split(summary[i]);
    ASSERT_EQ(c.size(), 10u) << summary[i];
    EXPECT_EQ(c[0], std::to_string(i));
    EXPECT_TRUE(c[2] == "0" || c[2] == "1") << c[2];
    EXPECT_TRUE(c[3] == "0" || c[3] == "1") << c[3];
  }
  // The shared reader accepts it too.
  EXPECT_EQ(io::read_summary_csv(out_dir() + "/summary.csv").size(), 2u);

  const std::vector<std::string> trace = read_lines(out_dir() + "/iteration_1.csv");
  ASSERT_FALSE(trace.empty());
  EXPECT_EQ(trace[0], kTraceHeader);
  EXPECT_EQ(trace.size(), 1u + 2500u);  // 0.5 s / 2e-4 s
  EXPECT_EQ(split(trace[1]).size(), 14u);
  EXPECT_EQ(split(trace[1])[0], "0.000000");
  EXPECT_TRUE(fs::exists(out_dir() + "/iteration_2.csv"));
  EXPECT_FALSE(fs::exists(out_dir() + "/iteration_3.csv"));
}

TEST_F(PamSim, PrintsProgressAndTheSummaryTable) {
  ASSERT_EQ(run("--iterations 1 --set trial.duration=0.5 --no-traces --out '" + out_dir() + "'"), 0);
  const std::string out = read_all(out_path());
  EXPECT_NE(out.find("iteration   1/1"), std::string::npos) << out;
  EXPECT_NE(out.find("summary.csv"), std::string::npos) << out;
}

TEST_F(PamSim, TracePeriodDecimatesTheTraceRows) {
  // 0.5 s at 0.2 ms = 2500 samples; a row every 1 ms = every 5th sample -> 500 rows.
  ASSERT_EQ(run("--iterations 1 --set trial.duration=0.5 --period 2e-4 --trace-period 1e-3 --quiet --out '" +
                out_dir() + "'"),
            0)
      << read_all(err_path());
  const std::vector<std::string> trace = read_lines(out_dir() + "/iteration_1.csv");
  ASSERT_EQ(trace.size(), 1u + 500u);
  EXPECT_EQ(split(trace[1])[0], "0.000000");
  EXPECT_EQ(split(trace[2])[0], "0.001000");
}

TEST_F(PamSim, NoTracesWritesNoIterationFile) {
  ASSERT_EQ(run("--iterations 1 --set trial.duration=0.5 --no-traces --quiet --out '" + out_dir() + "'"), 0);
  EXPECT_TRUE(fs::exists(out_dir() + "/summary.csv"));
  EXPECT_FALSE(fs::exists(out_dir() + "/iteration_1.csv"));
}

TEST_F(PamSim, LawPaperRunsTheThreeLawsOfThePaperInSubfolders) {
  const int code =
      run("--law paper --iterations 1 --set trial.duration=0.5 --no-traces --quiet --out '" + out_dir() + "'");
  EXPECT_EQ(code, 0) << read_all(err_path());
  for (const char* law : {"blf", "unconstrained", "fixed-layer"}) {
    const std::vector<std::string> summary = read_lines(out_dir() + "/" + law + "/summary.csv");
    ASSERT_EQ(summary.size(), 2u) << law;
    EXPECT_EQ(summary[0], kSummaryHeader);
  }
  EXPECT_FALSE(fs::exists(out_dir() + "/pd-ilc"));
  EXPECT_FALSE(fs::exists(out_dir() + "/summary.csv"));
  EXPECT_NE(read_all(out_path()).find("Side by side"), std::string::npos);
}

TEST_F(PamSim, ABadPeriodExitsWithCode2AndNamesTheKey) {
  EXPECT_EQ(run("--period -1 --out '" + out_dir() + "'"), 2);
  const std::string err = read_all(err_path());
  EXPECT_NE(err.find("trial.period"), std::string::npos) << err;
  EXPECT_NE(err.find("-1"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out_dir() + "/summary.csv"));
}

TEST_F(PamSim, AnUnknownSetKeyExitsWithCode2) {
  EXPECT_EQ(run("--set law.gama1=3 --out '" + out_dir() + "'"), 2);
  EXPECT_NE(read_all(err_path()).find("law.gama1"), std::string::npos);
}

TEST_F(PamSim, AMissingConfigFileExitsWithCode2) {
  const std::string missing = (dir_ / "no_such_experiment.yaml").string();
  EXPECT_EQ(run("--config '" + missing + "' --out '" + out_dir() + "'"), 2);
  EXPECT_NE(read_all(err_path()).find("no_such_experiment.yaml"), std::string::npos);
}

TEST_F(PamSim, AConfigFileIsReadAndFlagsOverrideIt) {
  const std::string yaml = (dir_ / "experiment.yaml").string();
  {
    std::ofstream f(yaml);
    f << "trial:\n  duration: 0.2\n  iterations: 5\n";
  }
  ASSERT_EQ(
      run("--config '" + yaml + "' --iterations 1 --period 2e-4 --trace-period 0 --quiet --out '" + out_dir() + "'"), 0)
      << read_all(err_path());
  EXPECT_EQ(read_lines(out_dir() + "/summary.csv").size(), 2u);              // --iterations 1 wins
  EXPECT_EQ(read_lines(out_dir() + "/iteration_1.csv").size(), 1u + 1000u);  // 0.2 s / 2e-4 s
}

TEST_F(PamSim, PrintConfigExitsZeroAndPrintsTheKeys) {
  EXPECT_EQ(run("--print-config"), 0);
  const std::string out = read_all(out_path());
  EXPECT_NE(out.find("gamma1:"), std::string::npos);
  EXPECT_NE(out.find("period:"), std::string::npos);
  // The rig-safety keys of issue 24, each with its unit and range.
  EXPECT_NE(out.find("  module_watchdog: 0.2  # [s] the I/O module's own watchdog"), std::string::npos);
  EXPECT_NE(out.find("  module_watchdog_register: -1  # holding register of the module's watchdog time"),
            std::string::npos);
  EXPECT_NE(out.find("; [-1, 65535]\n  module_watchdog_unit: 0.001  # [s] seconds per count"), std::string::npos);
  EXPECT_NE(out.find("  safe_l_register: -1  #"), std::string::npos);
  EXPECT_NE(out.find("  safe_r_register: -1  #"), std::string::npos);
  EXPECT_NE(out.find("  allow_unsecured: false  #"), std::string::npos);
  EXPECT_NE(out.find("  safe_output: vent  #"), std::string::npos);
  EXPECT_NE(out.find("plant.backend gateway: at most 0.1 s or 5 periods"), std::string::npos);
  // It is a loadable experiment.
  EXPECT_NO_THROW(config::load_experiment_string(out));
}

TEST_F(PamSim, PrintConfigWithAFilePrintsTheFilesValuesAndTheFlags) {
  const std::string yaml = (dir_ / "robust.yaml").string();
  {
    std::ofstream f(yaml);
    f << "trial:\n  period: 0.001\nlaw:\n  robust:\n    q_cutoff_hz: 10\n";
  }
  EXPECT_EQ(run("--config '" + yaml + "' --seed 4 --set law.robust.leakage=0.002 --print-config"), 0);
  const std::string out = read_all(out_path());
  EXPECT_NE(out.find("period: 0.001  #"), std::string::npos) << out;
  EXPECT_NE(out.find("q_cutoff_hz: 10  #"), std::string::npos);
  EXPECT_NE(out.find("leakage: 0.002  #"), std::string::npos);
  EXPECT_NE(out.find("seed: 4  #"), std::string::npos);
  const config::Experiment back = config::load_experiment_string(out);
  EXPECT_EQ(back.trial.period, 0.001);
  EXPECT_EQ(back.law.adaptive.robust.q_cutoff_hz, 10.0);
}

TEST_F(PamSim, PrintConfigWithABadFileExitsWithCode2) {
  const std::string yaml = (dir_ / "bad.yaml").string();
  {
    std::ofstream f(yaml);
    f << "law:\n  robust:\n    leakage: 2\n";
  }
  EXPECT_EQ(run("--config '" + yaml + "' --print-config"), 2);
  EXPECT_NE(read_all(err_path()).find("law.robust.leakage"), std::string::npos);
}

// Section V, every law, 15 iterations: summary.csv byte for byte as pam-sim wrote it before the
// robust-learning keys existed (golden/ holds the files of commit ae5686e). With law.robust.* at
// their defaults nothing of the printed laws may change.
TEST_F(PamSim, Section5SummariesAreByteIdenticalToThoseBeforeTheRobustKeys) {
  ASSERT_EQ(run("--law all --iterations 15 --no-traces --quiet --out '" + out_dir() + "'"), 0) << read_all(err_path());
  for (const char* law : {"blf", "unconstrained", "fixed-layer", "pd-ilc"}) {
    const std::string golden = read_all(std::string(PAM_GOLDEN_DIR) + "/section5-" + law + "-summary.csv");
    ASSERT_FALSE(golden.empty()) << law;
    EXPECT_EQ(read_all(out_dir() + "/" + law + "/summary.csv"), golden) << law;
  }
}

TEST_F(PamSim, AnUnknownFlagExitsWithCode2) { EXPECT_EQ(run("--no-such-flag"), 2); }

// The law registry's names, one a line (pam-report reads them), and nothing run or written.
TEST_F(PamSim, ListLawsPrintsEveryLawOfTheRegistryOneALine) {
  EXPECT_EQ(run("--list-laws --out '" + out_dir() + "'"), 0) << read_all(err_path());
  EXPECT_EQ(read_lines(out_path()), math::law_names());
  EXPECT_EQ(read_all(err_path()), "");
  EXPECT_FALSE(fs::exists(out_dir()));
}

TEST_F(PamSim, LawHelpNamesEveryLawOfTheRegistry) {
  EXPECT_EQ(run("--help"), 0);
  const std::string out = read_all(out_path());
  EXPECT_NE(out.find("--list-laws"), std::string::npos) << out;
  for (const auto& law : math::law_names()) EXPECT_NE(out.find(law + " | "), std::string::npos) << law << "\n" << out;
  EXPECT_NE(out.find("| paper (blf, unconstrained, fixed-layer) | all"), std::string::npos) << out;
}

TEST_F(PamSim, ADivergingRunExitsWithCode3) {
  EXPECT_EQ(run("--iterations 2 --set trial.duration=0.5 --set plant.x1_limit=0.01 --quiet --no-traces --out '" +
                out_dir() + "'"),
            3);
  EXPECT_NE(read_all(err_path()).find("diverged"), std::string::npos);
  EXPECT_EQ(read_lines(out_dir() + "/summary.csv").size(), 2u);  // stopped after iteration 1
}

// In-process: option parsing and experiment building.
TEST(SimOptionsParsing, LawPaperAndFlagsBecomeOverrides) {
  std::vector<std::string> args = {"pam-sim",  "--law", "paper", "--iterations", "4",          "--seed", "9",
                                   "--period", "1e-3",  "--set", "law.gamma1=3", "--no-traces"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  SimOptions o;
  int code = -1;
  ASSERT_TRUE(parse_sim_options(static_cast<int>(argv.size()), argv.data(), o, code));
  EXPECT_EQ(o.laws, (std::vector<std::string>{"blf", "unconstrained", "fixed-layer"}));
  EXPECT_FALSE(o.traces);
  EXPECT_EQ(o.overrides,
            (std::vector<std::string>{"law.gamma1=3", "trial.iterations=4", "trial.seed=9", "trial.period=1e-3"}));
  const std::vector<config::Experiment> e = make_experiments(o);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[1].law.kind, math::LawKind::Unconstrained);
  EXPECT_EQ(e[0].trial.iterations, 4u);
  EXPECT_EQ(e[0].trial.seed, 9u);
  EXPECT_DOUBLE_EQ(e[0].law.adaptive.gamma1, 3.0);
  EXPECT_DOUBLE_EQ(e[2].law.adaptive.period, 1e-3);  // validate() propagated the period
}

TEST(SimOptionsParsing, LawAllAddsPdIlc) {
  std::vector<std::string> args = {"pam-sim", "--law", "all"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  SimOptions o;
  int code = -1;
  ASSERT_TRUE(parse_sim_options(static_cast<int>(argv.size()), argv.data(), o, code));
  EXPECT_EQ(o.laws.size(), 4u);
  EXPECT_EQ(o.laws.back(), "pd-ilc");
}

TEST(SimOptionsParsing, SetWithoutEqualsIsAConfigError) {
  SimOptions o;
  o.overrides = {"law.gamma1"};
  EXPECT_THROW(make_experiments(o), config::ConfigError);
}

}  // namespace
}  // namespace pam::services
