// The experiment schema: every key with its default, unit, accepted range and a one-line
// description; loading from YAML, overriding single keys (command-line flags), validation.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/experiment.hpp"
#include "math/reference.hpp"

namespace pam::config {

struct ParamInfo {
  std::string key;
  std::string default_value;
  std::string unit;
  std::string range;
  std::string description;
};

// All keys, in file order, with the defaults of Experiment{}.
std::vector<ParamInfo> experiment_schema();

// A YAML document of all keys at their defaults, each with its comment (pam-sim --print-config).
std::string default_experiment_yaml();
// The same document with the values of x (pam-sim --config F --print-config), numbers to 10 digits.
std::string experiment_yaml(const Experiment& x);

// Reads a YAML experiment file over the defaults. Unknown keys, wrong types and values out of
// range throw ConfigError naming the key. Does not run validate().
Experiment load_experiment_file(const std::string& path);
Experiment load_experiment_string(const std::string& yaml);

// Sets one key from its text form, with the same checks as the file ("law.name", "blf").
void set_value(Experiment& e, const std::string& key, const std::string& value);
// One key's value in the same text form ("security.enabled" -> "true"). Throws ConfigError for an
// unknown key.
std::string get_value(const Experiment& e, const std::string& key);

// The experiment of a service: the file (or the defaults when path is empty), then each
// "key=value" override, then validate(). Throws ConfigError.
Experiment load_experiment(const std::string& path, const std::vector<std::string>& overrides);

// Cross-key checks (duration a multiple of the period, bounds ordered, reference file
// readable, ...) and propagation of shared values (period, u_o, lambda, mu) into the law.
// Throws ConfigError.
void validate(Experiment& e);

// An experiment file is at most this big (a trajectory goes in reference.file, a CSV).
inline constexpr std::uintmax_t kMaxExperimentFileBytes = 1u << 20;

// The most samples an iteration may have: 2^32 (a sample index then fits every counter, the
// sample times k Ts are exact, and the profile's size fits a size_t many times over).
inline constexpr std::uint64_t kMaxSamples = 4294967296ull;

// What an experiment needs in memory, counted from the buffers the programs hold, with
// P = samples x the law's profile width x 8 bytes (one learned profile):
//   pam-controller 3 P: ControllerCore's prev and next, and the download being re-assembled at
//                       start (ProfileAssembler) before it replaces prev;
//   pam-memory     3 P: at a load, SQLite's copy of the blob, the profile read from it
//                       (ProfileStore::load) and the one sent before (MemoryService::profile_);
//                       at an upload, the transfer being assembled and profile_ (2 P). Worst case,
//                       with the 4 unfinished transfers MemoryServer keeps at most, about 6 P;
//                       the estimate counts the normal peak;
//   pam-sim        2 P: SimRunner's prev and next (traces go to the file as they are made);
//   pam-plant, pam-monitor: no per-sample buffers (the live page keeps at most --http-points rows);
//   and per iteration, kRowBytes for each summary row kept: once in pam-controller, twice in
//   pam-sim (its rows and results) and in pam-monitor (its two maps of rows).
// The services run on one host (pamctl up): the total is controller + memory + monitor, about
// 6 P (+ 3 kRowBytes per iteration). validate()
// refuses an experiment whose total is above the limit: half of this machine's memory (the
// smaller of the physical RAM, sysconf(_SC_PHYS_PAGES), and the cgroup's memory.max).
inline constexpr std::size_t kRowBytes = 256;
struct MemoryEstimate {
  std::uint64_t samples = 0;
  int width = 0;             // doubles per sample of the law's profile
  double profile_bytes = 0;  // P
  double controller_bytes = 0, memory_bytes = 0, sim_bytes = 0, total_bytes = 0;
  double limit_bytes = 0;
  std::string limit_source;  // "half of this machine's 23.4 GiB of RAM"
  std::string text() const;  // one line for --check-config
};
// The estimate of e (whose trial and law are in range; samples within kMaxSamples). Does not check.
MemoryEstimate memory_estimate(const Experiment& e);
// "29.4 MiB", "1.5 GiB": bytes for messages.
std::string format_bytes(double bytes);

// The lineage identity (16 hex digits), the hash in the learning lineage's key: what a stored
// profile means. The law, the trial's period and duration, the reference (the CSV file's content,
// not its name), the valve mapping, and for the adaptive laws lambda, mu and the fuzzy sets. Not
// the gains, bounds or safeguard: changing a gain continues what was learned. Keys added later (the
// robust variant's) count only when they differ from their default. A profile of another identity is
// not used.
std::string lineage_identity(const Experiment& e);

// The former lineage hash (before 2026-12-16's law-scoped identity): every law key, the gains too.
// pam-controller sends it beside the identity, and pam-memory continues a lineage stored under it.
std::string law_config_hash(const Experiment& e);

// The reference of an experiment (reads the CSV file for kind csv). Throws ConfigError.
std::unique_ptr<math::Reference> make_reference(const Experiment& e);

}  // namespace pam::config
