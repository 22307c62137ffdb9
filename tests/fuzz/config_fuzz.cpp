// The YAML config loader: config::load_experiment(file, overrides), what every service and
// pam-sim run at start. The input is the experiment file's text up to the first NUL byte, then
// one `--set key=value` override per NUL-separated piece after it (the seed corpus: the files of
// deploy/experiments, a few with overrides). The text goes to a file in a scratch folder, as a
// user's file would.
//
// Properties: load_experiment throws nothing but config::ConfigError (a yaml-cpp exception, a
// std::out_of_range from a number, or an allocation failure escaping is a crash: the services
// would abort); an experiment that loads is printed (pam-sim --print-config) and the printed text
// loads and validates again, printing the same text; its lineage identity and memory estimate are
// computed without a throw.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "fuzz/fuzz_support.hpp"

namespace {

const std::string& experiment_path() {
  static const std::string p = pam::fuzz::scratch_dir() + "/experiment.yaml";
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  pam::fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string yaml = input.substr(0, nul);
  std::vector<std::string> overrides;
  for (std::size_t at = nul; at != std::string::npos && overrides.size() < 16;) {
    const std::size_t next = input.find('\0', at + 1);
    overrides.push_back(input.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    at = next;
  }
  {
    std::ofstream f(experiment_path(), std::ios::binary | std::ios::trunc);
    f << yaml;
  }

  pam::config::Experiment e;
  try {
    e = pam::config::load_experiment(experiment_path(), overrides);
  } catch (const pam::config::ConfigError&) {
    return 0;  // refused with a message naming the key: what bad input must get
  }
  // Accepted: the derived values a service computes next.
  (void)pam::config::lineage_identity(e);
  (void)pam::config::law_config_hash(e);
  (void)pam::config::memory_estimate(e).text();

  // pam-sim --config F --print-config: the printed experiment loads and validates again, the same.
  const std::string printed = pam::config::experiment_yaml(e);
  pam::config::Experiment again;
  try {
    again = pam::config::load_experiment_string(printed);
    pam::config::validate(again);
  } catch (const pam::config::ConfigError& err) {
    std::fprintf(stderr, "--print-config of an accepted experiment does not load: %s\n---\n%s---\n", err.what(),
                 printed.c_str());
    pam::fuzz::fail("the printed experiment loads again");
  }
  PAM_FUZZ_CHECK(pam::config::experiment_yaml(again) == printed);
  return 0;
}
