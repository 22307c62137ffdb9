#include "services/common/realtime.hpp"

#include <alloca.h>
#include <fcntl.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "util/cpu_list.hpp"

namespace pam::services {
namespace {

int online_cpus() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int c : v) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

bool set_affinity(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return sched_setaffinity(0, sizeof(set), &set) == 0;
}

// Touches `bytes` of the stack so that its pages are resident (and, after mlockall, locked).
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  volatile unsigned char* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
}

}  // namespace

std::string damon_warning(const std::string& root) {
  const std::filesystem::path dir = std::filesystem::path(root) / "kernel/mm/damon/admin/kdamonds";
  std::error_code ec;
  std::string on;
  for (const auto& d : std::filesystem::directory_iterator(dir, ec)) {
    std::ifstream state(d.path() / "state");
    std::string word;
    if (!(state >> word) || word != "on") continue;
    std::string sample;
    std::ifstream(d.path() / "contexts/0/monitoring_attrs/intervals/sample_us") >> sample;
    on += (on.empty() ? "" : ", ") + d.path().filename().string() +
          (sample.empty() ? std::string()
                          : " (sampling every " + std::to_string(std::atol(sample.c_str()) / 1000) + " ms)");
  }
  if (on.empty()) return "";
  return "the kernel's DAMON memory monitor is on (kdamond " + on +
         "): each sampling can stall the loop's CPUs for milliseconds on a virtual machine; for real time turn it "
         "off (echo off > " +
         (dir / "N/state").string() + ") or expect late commands and watchdog trips";
}

RealtimeState enter_realtime(const config::Experiment& e, const char* who, LoopRole role) {
  RealtimeState st;
  const auto& rt = e.plant_service;
  if (!rt.realtime()) return st;
  const bool controller = role == LoopRole::Controller;
  const int priority = controller ? e.controller_service.priority(rt) : rt.realtime_priority;
  const std::string& cpu_text = controller ? e.controller_service.cpus(rt) : rt.realtime_cpus;
  std::vector<std::string> refused;
  if (rt.lock_memory) {
    rlimit lim{};
    getrlimit(RLIMIT_MEMLOCK, &lim);
    if (geteuid() != 0 && lim.rlim_cur != RLIM_INFINITY) {
      refused.push_back("memory lock (the memory-lock limit is " + std::to_string(lim.rlim_cur / 1024) +
                        " KiB: LimitMEMLOCK=infinity or root)");
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      refused.push_back(std::string("memory lock (") + std::strerror(errno) + ")");
    } else {
      prefault_stack(512 * 1024);
      st.memory_locked = true;
    }
  }
  const int online = online_cpus();
  std::vector<int> cpus = util::parse_cpu_list(cpu_text, online);  // checked with the config
  std::vector<int> present;
  for (int c : cpus)
    if (c < online) present.push_back(c);
  if (!cpus.empty() && present.size() != cpus.size())
    refused.push_back("CPUs " + cpu_text + " (this machine has " + std::to_string(online) + " online)");
  if (!present.empty()) {
    if (set_affinity(present))
      st.cpus = present;
    else
      refused.push_back(std::string("CPU affinity (") + std::strerror(errno) + ")");
  }
  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0)
      st.fifo = true;
    else
      refused.push_back("SCHED_FIFO " + std::to_string(priority) + " (" + std::strerror(errno) +
                        ": root, CAP_SYS_NICE or LimitRTPRIO)");
    // Held for the process's life: the CPU leaves no deep idle state between ticks (root only).
    const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    if (fd >= 0) {
      const std::int32_t zero = 0;
      if (write(fd, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) close(fd);
    }
  }
  if (const std::string damon = damon_warning(); !damon.empty()) spdlog::warn("{}: {}", who, damon);
  spdlog::info("{} real time: SCHED_FIFO {}, memory {}, CPUs {}", who,
               st.fifo ? std::to_string(priority) : std::string("off"), st.memory_locked ? "locked" : "not locked",
               st.cpus.empty() ? std::string("any") : join(st.cpus));
  if (!refused.empty()) {
    std::string what;
    for (const auto& r : refused) what += (what.empty() ? "" : "; ") + r;
    spdlog::warn("{}: refused: {}; going on without it (late commands show the cost)", who, what);
  }
  return st;
}

std::vector<int> loop_cpus(const config::Experiment& e, int online) {
  const auto& ps = e.plant_service;
  std::vector<int> rt = util::parse_cpu_list(ps.realtime_cpus, online);
  for (int c : util::parse_cpu_list(e.controller_service.cpus(ps), online)) rt.push_back(c);
  std::sort(rt.begin(), rt.end());
  rt.erase(std::unique(rt.begin(), rt.end()), rt.end());
  return rt;
}

void keep_off_realtime_cpus(const config::Experiment& e, const char* who) {
  if (!e.plant_service.realtime()) return;
  const int online = online_cpus();
  const std::vector<int> rt = loop_cpus(e, online);
  if (rt.empty()) return;
  std::vector<int> rest;
  for (int c = 0; c < online; ++c)
    if (std::find(rt.begin(), rt.end(), c) == rt.end()) rest.push_back(c);
  if (rest.empty()) {  // the loop has every CPU: nowhere else to go (SCHED_OTHER: its threads come first)
    spdlog::info("{}: the real-time loop has every CPU ({}); running beside it at normal priority", who, join(rt));
    return;
  }
  // The loop's CPUs as the experiment names them: "last", or "last and the controller's 0".
  const std::string& ctl = e.controller_service.cpus(e.plant_service);
  const std::string named =
      e.plant_service.realtime_cpus + (ctl == e.plant_service.realtime_cpus ? "" : " and the controller's " + ctl);
  if (set_affinity(rest))
    spdlog::info("{}: on CPUs {}, off the real-time loop's {} ({})", who, join(rest), named, join(rt));
  else
    spdlog::warn("{}: could not keep off CPUs {} ({})", who, join(rt), std::strerror(errno));
}

PiMutex::PiMutex() {
  pthread_mutexattr_t a;
  pthread_mutexattr_init(&a);
  pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  const int rc = pthread_mutex_init(&m_, &a);
  pthread_mutexattr_destroy(&a);
  if (rc != 0) throw std::runtime_error(std::string("pthread_mutex_init: ") + std::strerror(rc));
}
PiMutex::~PiMutex() { pthread_mutex_destroy(&m_); }
void PiMutex::lock() { pthread_mutex_lock(&m_); }
void PiMutex::unlock() { pthread_mutex_unlock(&m_); }

}  // namespace pam::services
