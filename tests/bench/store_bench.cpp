// The store benchmark of issue 14, part 3: what one learned blf iteration at 0.1 ms takes in the
// store and how long it takes to commit, on real profiles (learned by pam-sim's SimRunner from the
// default experiment, the same code and configuration pam-sim runs), then the footprint of a
// default 15-iteration run and of many commits.
//   store_bench [--iterations 15] [--commits 1000] [--dir DIR] [--analyze] [--dump FILE]
// Prints:
//   - stored bytes of the last iteration and the ratio raw / stored; encode, decode times;
//   - --analyze: per transform and zstd level the ratio, per byte plane the order-0 entropy and
//     zstd's size, per column group (w, theta, rho/varrho) the ratio: why the ratio is what it is;
//   - upload (chunks as the controller cuts them, through MemoryServer) and commit times of a
//     default 15-iteration run, and the database (memory.sqlite + -wal) after it;
//   - `--commits` commits of those profiles in turn through MemoryServer with the default retention:
//     database size and the process's RSS at the start, middle and end.
// Everything runs in this process through pam-memory's own core (MemoryServer on ProfileStore):
// the DDS transfer itself is not included (tests/README.md, "The store", says why and what it adds).
// --dump writes the planes of the default transform of the last iteration, for xz and zstd -19
// (tests/bench/store_bench.sh). Exits 0 whatever the figures are: it is a benchmark.
#include <CLI/CLI.hpp>

#include <zstd.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/experiment_config.hpp"
#include "math/law_factory.hpp"
#include "services/common/wire.hpp"
#include "services/memory/memory_server.hpp"
#include "sim/sim_runner.hpp"
#include "store/profile_codec.hpp"
#include "support/process_rss.hpp"

namespace fs = std::filesystem;
using namespace pam;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

using test::rss_mb;  // tests/support/process_rss.hpp

double db_mb(const std::string& path) {
  std::error_code ec;
  double b = static_cast<double>(fs::file_size(path, ec));
  if (ec) b = 0;
  const auto wal = fs::file_size(path + "-wal", ec);
  if (!ec) b += static_cast<double>(wal);
  return b / 1e6;
}

// Order-0 entropy of a byte string, in bits per byte.
double entropy(const std::uint8_t* p, std::size_t n) {
  std::array<std::size_t, 256> h{};
  for (std::size_t i = 0; i < n; ++i) ++h[p[i]];
  double e = 0;
  for (auto c : h)
    if (c) {
      const double q = static_cast<double>(c) / static_cast<double>(n);
      e -= q * std::log2(q);
    }
  return e;
}

std::size_t zstd_size(const std::uint8_t* p, std::size_t n, int level) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(n));
  const std::size_t z = ZSTD_compress(out.data(), out.size(), p, n, level);
  return ZSTD_isError(z) ? n : std::min(z, n);
}

// The columns [first, last) of a profile, alone.
std::vector<double> columns(const std::vector<double>& p, std::size_t width, std::size_t first, std::size_t last) {
  std::vector<double> out;
  for (std::size_t s = 0; s < p.size() / width; ++s)
    for (std::size_t c = first; c < last; ++c) out.push_back(p[s * width + c]);
  return out;
}

const char* name(store::Transform t) {
  switch (t) {
    case store::Transform::Xor: return "xor";
    case store::Transform::Delta: return "delta";
    case store::Transform::Delta2: return "delta2";
  }
  return "?";
}

// Uploads `profile` as the controller does (4096-double chunks, wire::fill_chunk, the receiver's
// view) and commits it. Returns {upload ms, commit ms}; aborts on a refusal.
std::pair<double, double> upload_and_commit(services::MemoryServer& server, std::uint64_t lineage, std::uint32_t k,
                                            const std::vector<double>& profile) {
  const auto t0 = std::chrono::steady_clock::now();
  msg::ProfileChunk c;
  const std::size_t chunks = services::wire::chunk_count(profile.size());
  for (std::size_t i = 0; i < chunks; ++i) {
    services::wire::fill_chunk(c, lineage, k, 1000 + k, profile, i);
    if (!server.chunk(services::wire::view(c))) {
      std::fprintf(stderr, "store_bench: chunk %zu of iteration %u refused\n", i, k);
      std::exit(1);
    }
  }
  const double up = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  const services::Reply r =
      server.commit(lineage, k, 1000 + k, store::profile_checksum(profile.data(), profile.size()));
  const double commit = ms_since(t1);
  if (!r.ok) {
    std::fprintf(stderr, "store_bench: commit of iteration %u refused: %s\n", k, r.error.c_str());
    std::exit(1);
  }
  return {up, commit};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_bench: the learned-parameter store's size and speed on real blf profiles"};
  std::uint32_t iterations = 15, commits = 1000;
  std::string dir = "/tmp/pam_store_bench", dump;
  bool analyze = false;
  app.add_option("--iterations", iterations, "iterations learned (the default run has 15)")->capture_default_str();
  app.add_option("--commits", commits, "commits of the long run (0: none)")->capture_default_str();
  app.add_option("--dir", dir, "folder for the databases (emptied)")->capture_default_str();
  app.add_flag("--analyze", analyze, "transforms, levels, byte planes and column groups");
  app.add_option("--dump", dump, "write the default transform's planes of the last iteration here");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each figure as it comes, also into a file

  const config::Experiment e = config::load_experiment("", {});
  const auto law = math::make_law(e.law);
  const auto reference = config::make_reference(e);
  const auto width = static_cast<std::size_t>(law->profile_width());
  const std::size_t samples = e.trial.samples();
  sim::SimRunner runner(e.plant, *law, *reference, e.trial, e.metrics_params());
  std::vector<std::vector<double>> profiles;
  std::vector<double> prev(samples * width, 0.0);
  auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t k = 1; k <= iterations; ++k) {
    std::vector<double> next(prev.size(), 0.0);
    runner.run_iteration(k, prev.data(), next.data(), nullptr);  // the law's end_iteration included
    profiles.push_back(next);
    prev = std::move(next);
  }
  const std::vector<double>& last = profiles.back();
  const double raw = static_cast<double>(last.size() * 8);
  std::printf(
      "profiles: %u iterations of %s, %zu samples x %zu values (Ts = %g s, T = %g s), %.1f MB raw each; "
      "learned in %.0f ms\n",
      iterations, law->name(), samples, width, e.trial.period, e.trial.duration, raw / 1e6, ms_since(t0));

  // One iteration through the codec, as the store encodes it (one encoder kept from one commit to
  // the next: the first call also faults its buffers in).
  std::vector<double> enc_ms, dec_ms, sum_ms;
  store::ProfileEncoder encoder;
  std::vector<std::uint8_t> encoded;
  double first_ms = 0;
  for (int rep = 0; rep < 6; ++rep) {
    t0 = std::chrono::steady_clock::now();
    encoded = encoder.encode(last.data(), last.size(), width);
    (rep == 0 ? first_ms : enc_ms.emplace_back()) = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    const auto back = store::decode_profile(encoded.data(), encoded.size(), last.size());
    dec_ms.push_back(ms_since(t0));
    if (back.size() != last.size() || std::memcmp(back.data(), last.data(), last.size() * 8) != 0) {
      std::fprintf(stderr, "store_bench: the round trip is not bit-exact\n");
      return 1;
    }
    t0 = std::chrono::steady_clock::now();
    volatile std::uint64_t sum = store::profile_checksum(last.data(), last.size());
    (void)sum;
    sum_ms.push_back(ms_since(t0));
  }
  std::printf(
      "codec (default: %s, zstd %d, 2 threads): iteration %u stored in %.2f MB of %.2f MB: ratio %.3f; "
      "encode %.0f ms (first call %.0f ms), decode %.0f ms (medians of 5); round trip bit-exact; "
      "the profile's checksum (FNV-1a 64, computed at each end) %.0f ms\n",
      name(store::CodecOptions{}.transform), store::CodecOptions{}.level, iterations,
      static_cast<double>(encoded.size()) / 1e6, raw / 1e6, raw / static_cast<double>(encoded.size()), median(enc_ms),
      first_ms, median(dec_ms), median(sum_ms));
  std::vector<double> ratios;
  for (const auto& p : profiles) {
    ratios.push_back(raw / static_cast<double>(encoder.encode(p.data(), p.size(), width).size()));
  }
  std::printf("ratio over the %u iterations: min %.3f, median %.3f, max %.3f\n", iterations,
              *std::min_element(ratios.begin(), ratios.end()), median(ratios),
              *std::max_element(ratios.begin(), ratios.end()));

  if (analyze) {
    std::printf("\nanalysis of iteration %u:\n", iterations);
    for (const auto t : {store::Transform::Xor, store::Transform::Delta, store::Transform::Delta2}) {
      std::printf("  %-6s", name(t));
      for (const int level : {1, 3, 9, 19}) {
        t0 = std::chrono::steady_clock::now();
        const auto z = store::encode_profile(last.data(), last.size(), width, {level, t, 2});
        std::printf("  zstd %2d: %.3f (%4.0f ms)", level, raw / static_cast<double>(z.size()), ms_since(t0));
      }
      std::printf("\n");
    }
    const auto t = store::CodecOptions{}.transform;
    const auto planes = store::transform_planes(last.data(), last.size(), width, t);
    std::printf(
        "  byte planes of %s (0 = lowest mantissa byte): order-0 entropy [bits/byte], zstd 3 size / plane size\n",
        name(t));
    double bound = 0;
    for (std::size_t p = 0; p < 8; ++p) {
      const double h = entropy(planes.data() + p * last.size(), last.size());
      bound += h;
      std::printf("    plane %zu: %.3f bits/byte, zstd %.3f\n", p, h,
                  static_cast<double>(zstd_size(planes.data() + p * last.size(), last.size(), 3)) /
                      static_cast<double>(last.size()));
    }
    std::printf(
        "  order-0 entropy bound of the planes: ratio %.3f (a coder that sees each byte alone can do no better)\n",
        64.0 / bound);
    const std::size_t rules = width - 6;
    struct Group {
      const char* what;
      std::size_t first, last;
    };
    for (const Group g :
         {Group{"w0..w3", 0, 4}, Group{"theta0..", 4, 4 + rules}, Group{"rho, varrho", 4 + rules, width}}) {
      const auto cols = columns(last, width, g.first, g.last);
      const auto z = store::encode_profile(cols.data(), cols.size(), g.last - g.first);
      std::printf("  columns %-11s: %5.2f MB raw, ratio %.3f\n", g.what, static_cast<double>(cols.size() * 8) / 1e6,
                  static_cast<double>(cols.size() * 8) / static_cast<double>(z.size()));
    }
    // How many of each column's 52 mantissa bits change from one sample to the next (XOR's
    // highest set bit): bits below it that look random cannot be predicted from the samples before.
    std::vector<double> changed;
    for (std::size_t c = 0; c < width; ++c) {
      double sum = 0;
      for (std::size_t s = 1; s < samples; ++s) {
        std::uint64_t a, b;
        std::memcpy(&a, &last[(s - 1) * width + c], 8);
        std::memcpy(&b, &last[s * width + c], 8);
        const std::uint64_t x = a ^ b;
        sum += x ? 64 - __builtin_clzll(x) : 0;
      }
      changed.push_back(sum / static_cast<double>(samples - 1));
    }
    std::printf(
        "  bits that change from one sample to the next, mean per column: median %.1f, min %.1f, max %.1f of 64\n",
        median(changed), *std::min_element(changed.begin(), changed.end()),
        *std::max_element(changed.begin(), changed.end()));
    if (!dump.empty()) {
      std::ofstream out(dump, std::ios::binary);
      out.write(reinterpret_cast<const char*>(planes.data()), static_cast<std::streamsize>(planes.size()));
      std::printf("  planes written to %s (%zu bytes)\n", dump.c_str(), planes.size());
    }
  }

  fs::remove_all(dir);
  fs::create_directories(dir);
  // What the retention's work (prune, incremental vacuum, checkpoint) adds to a commit: the same
  // commits into a store that keeps everything (the WAL then grows to its autocheckpoint).
  {
    const std::string bare_db = dir + "/bare.sqlite";
    store::ProfileStore s(bare_db);
    services::MemoryServer server(s, e.rig);
    const services::Reply open =
        server.open(law->name(), config::lineage_identity(e), static_cast<std::uint32_t>(width), samples);
    if (!open.ok) return std::fprintf(stderr, "store_bench: %s\n", open.error.c_str()), 1;
    std::vector<double> commit;
    for (std::uint32_t k = 1; k <= std::min<std::uint32_t>(iterations, 6); ++k)
      commit.push_back(upload_and_commit(server, open.lineage_id, k, profiles[k - 1]).second);
    std::printf("\nwithout retention (nothing pruned, no checkpoint of ours): commit median %.0f ms of %zu\n",
                median(commit), commit.size());
  }
  // A default run: 15 iterations committed through pam-memory's core with the default retention.
  const std::string run_db = dir + "/run.sqlite";
  {
    store::ProfileStore s(run_db);
    s.set_retention(services::retention_of(e));
    services::MemoryServer server(s, e.rig);
    const services::Reply open =
        server.open(law->name(), config::lineage_identity(e), static_cast<std::uint32_t>(width), samples);
    if (!open.ok) return std::fprintf(stderr, "store_bench: %s\n", open.error.c_str()), 1;
    std::vector<double> up, commit, total;
    double peak = 0;
    for (std::uint32_t k = 1; k <= iterations; ++k) {
      const auto [u, c] = upload_and_commit(server, open.lineage_id, k, profiles[k - 1]);
      up.push_back(u);
      commit.push_back(c);
      total.push_back(u + c);
      peak = std::max(peak, db_mb(run_db));  // before the checkpoint: the WAL holds the iteration
      s.wait_for_checkpoint();               // as the next iteration's 7 s would
      peak = std::max(peak, db_mb(run_db));
    }
    std::printf(
        "\ndefault run (retention keep_latest %d, keep_every %d, max_mb %d): %u commits: upload (chunks "
        "into MemoryServer) median %.0f ms, commit median %.0f ms (max %.0f), upload + commit median %.0f ms\n",
        e.retention.keep_latest, e.retention.keep_every, e.retention.max_mb, iterations, median(up), median(commit),
        *std::max_element(commit.begin(), commit.end()), median(total));
    std::printf(
        "database after %u iterations: %.1f MB (memory.sqlite + -wal; largest seen after a commit %.1f MB), "
        "%zu iterations kept\n",
        iterations, db_mb(run_db), peak, s.iterations(static_cast<std::int64_t>(open.lineage_id)).size());
  }

  if (commits > 0) {
    const std::string long_db = dir + "/long.sqlite";
    store::ProfileStore s(long_db);
    s.set_retention(services::retention_of(e));
    services::MemoryServer server(s, e.rig);
    const services::Reply open =
        server.open(law->name(), config::lineage_identity(e), static_cast<std::uint32_t>(width), samples);
    if (!open.ok) return std::fprintf(stderr, "store_bench: %s\n", open.error.c_str()), 1;
    std::printf("\n%u commits of 0.1 ms blf profiles (the %u above in turn), default retention:\n", commits,
                iterations);
    std::printf("  start: database %.1f MB, RSS %.1f MB\n", db_mb(long_db), rss_mb());
    t0 = std::chrono::steady_clock::now();
    double max_db = 0;
    std::vector<double> times;
    for (std::uint32_t k = 1; k <= commits; ++k) {
      const auto [u, c] = upload_and_commit(server, open.lineage_id, k, profiles[(k - 1) % profiles.size()]);
      times.push_back(u + c);
      max_db = std::max(max_db, db_mb(long_db));
      s.wait_for_checkpoint();
      if (k == 1 || k == commits / 2 || k == commits)
        std::printf("  after commit %4u: database %.1f MB, RSS %.1f MB\n", k, db_mb(long_db), rss_mb());
    }
    std::printf("  %u commits in %.0f s (upload + commit median %.0f ms); largest database seen %.1f MB\n", commits,
                ms_since(t0) / 1000, median(times), max_db);
  }
  fs::remove_all(dir);
  return 0;
}
