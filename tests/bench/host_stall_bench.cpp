// Does the machine itself stop a CPU? One thread per CPU, pinned, SCHED_OTHER, no system call while it
// runs: it reads CLOCK_MONOTONIC in a loop, and a gap between two reads longer than a millisecond is
// time the CPU was taken from it (an interrupt is microseconds; a kernel thread under preemption "none"
// shows in `perf record -e sched:sched_switch`; a vCPU the hypervisor did not run shows as nothing at all
// on that CPU, not even its timer tick: tests/README.md, "Real time"). With --duty below 1 each thread
// spins that share of every --period-us and sleeps to the next period (clock_nanosleep), the lateness
// of each wake-up counted as a gap too, so a CPU can be loaded as the real-time loop loads it.
//   host_stall_bench --cpus 0,1 --seconds 30 [--duty 1] [--period-us 1000] [--list-ms 10]
// Prints one line per CPU: busy share, gaps over 1, 10 and 50 ms, the longest, the time in gaps over
// 10 ms; then every gap over --list-ms with its start (seconds since the start), CPUs together, so
// that a stall of the whole machine (the same moment on every CPU) tells itself from one CPU's.
#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

double now() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Gap {
  int cpu;
  double at;  // s since the start
  double ms;
};

struct Result {
  int cpu = 0;
  double busy = 0.0;  // s spun
  long over1 = 0, over10 = 0, over50 = 0;
  double max_ms = 0.0, lost10_ms = 0.0;
  std::vector<Gap> gaps;  // over list_ms
  bool pinned = false;
};

void note(Result& r, double at, double gap_s, double list_ms) {
  const double ms = gap_s * 1e3;
  if (ms <= 1.0) return;
  ++r.over1;
  if (ms > 10.0) {
    ++r.over10;
    r.lost10_ms += ms;
  }
  if (ms > 50.0) ++r.over50;
  r.max_ms = std::max(r.max_ms, ms);
  if (ms > list_ms) r.gaps.push_back({r.cpu, at, ms});
}

void run(Result& r, double t0, double seconds, double duty, double period, double list_ms) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(r.cpu, &set);
  r.pinned = pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
  if (!r.pinned) return;  // (main says so; a thread on any CPU would measure nothing of one)
  timespec start{};
  start.tv_sec = static_cast<time_t>(t0);
  start.tv_nsec = static_cast<long>((t0 - static_cast<double>(start.tv_sec)) * 1e9);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &start, nullptr);  // every CPU starts together
  const double end = t0 + seconds;
  double next = t0;  // the start of the current period
  double last = now();
  while (last < end) {
    const double spin_until = duty >= 1.0 ? end : next + duty * period;
    while (last < spin_until) {  // spin: any gap between two reads is time taken from this thread
      const double t = now();
      note(r, last - t0, t - last, list_ms);
      r.busy += std::min(t - last, 1e-3);
      last = t;
    }
    if (duty >= 1.0) break;
    next += period;
    const double wake = std::max(next, now());
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wake);
    ts.tv_nsec = static_cast<long>((wake - static_cast<double>(ts.tv_sec)) * 1e9);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    last = now();
    note(r, wake - t0, last - wake, list_ms);  // a late wake-up: the CPU was not given back in time
    if (last > next + period) next = last;     // skip the periods lost, as a real-time loop would
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"host_stall_bench: gaps in a pinned spin loop per CPU (the machine taking a CPU away)"};
  std::vector<int> cpus{0};
  double seconds = 30.0, duty = 1.0, period_us = 1000.0, list_ms = 10.0;
  app.add_option("--cpus", cpus, "CPUs, one thread each")->delimiter(',')->capture_default_str();
  app.add_option("--seconds", seconds)->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  app.add_option("--duty", duty, "share of each period spun (1: all the time)")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  app.add_option("--period-us", period_us)->check(CLI::Range(100.0, 1e6))->capture_default_str();
  app.add_option("--list-ms", list_ms, "list every gap longer than this")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<Result> results(cpus.size());
  std::vector<std::thread> threads;
  const double t0 = now() + 0.05;
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    results[i].cpu = cpus[i];
    threads.emplace_back(run, std::ref(results[i]), t0, seconds, duty, period_us * 1e-6, list_ms);
  }
  for (auto& t : threads) t.join();
  std::vector<Gap> all;
  for (const auto& r : results) {
    if (!r.pinned) {
      std::fprintf(stderr, "host_stall_bench: could not pin a thread to CPU %d\n", r.cpu);
      return 1;
    }
    std::printf(
        "cpu %d: busy %.1f %% of %.0f s, gaps over 1 ms %ld, over 10 ms %ld, over 50 ms %ld, longest %.1f ms, "
        "%.1f ms in gaps over 10 ms (%.3f %%)\n",
        r.cpu, 100.0 * r.busy / seconds, seconds, r.over1, r.over10, r.over50, r.max_ms, r.lost10_ms,
        r.lost10_ms / (10.0 * seconds));
    all.insert(all.end(), r.gaps.begin(), r.gaps.end());
  }
  std::printf("start: CLOCK_MONOTONIC %.6f s\n", t0);
  std::sort(all.begin(), all.end(), [](const Gap& a, const Gap& b) { return a.at < b.at; });
  for (const auto& g : all) std::printf("  gap on cpu %d at %.3f s: %.1f ms\n", g.cpu, g.at, g.ms);
  return 0;
}
