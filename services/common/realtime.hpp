// Real-time set-up of the processes of a realtime loop (pam-plant, pam-controller,
// pam-rig-emulator), the way real-time Linux control is tuned, from the experiment (plant.*, and
// controller.* for pam-controller where it differs):
//   - plant.lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE) and a pre-faulted stack, so that no page
//     fault stalls the loop; only where the memory-lock limit allows it (root, or LimitMEMLOCK=infinity
//     in the systemd unit), since MCL_FUTURE under a finite limit would make later allocations fail;
//   - plant.realtime_cpus: the CPUs the process (and every thread it creates later) runs on;
//   - plant.realtime_priority: SCHED_FIFO at that priority (root, CAP_SYS_NICE or LimitRTPRIO);
//   - /dev/cpu_dma_latency held at 0 (no deep C-state between ticks) where it can be opened.
// Called first, before the DDS participant exists, so that Fast DDS's threads inherit all of it.
// Whatever is refused is said in one warning and the process goes on with normal scheduling: an
// experiment moves between machines, and the late counts in the final line show the cost.
// pam-memory and pam-monitor call keep_off_realtime_cpus(): the CPUs of neither plant nor controller.
// Fast DDS 2.9.1 has no thread settings (2.12 added them): its threads take the scheduling of the
// thread that creates them, so the process enters its priority first.
// Every thread of a loop process runs at that one priority: none above or below the others. With
// DDS Security each of them takes OpenSSL's global locks (EVP_PKEY_new's, for every payload's
// session key), and glibc's rwlock spins when a writer finds another thread in the middle of a
// phase change. Under SCHED_FIFO on one CPU a thread above the holder then spins for good: the
// plant's tick thread, one step above the receive threads and two above the main thread, spun
// 100 % in CRYPTO_THREAD_write_lock (perf, 2026-12-24) while the holder never ran again, plant
// and controller starved until pamctl killed them 30 s later (Distributed.realtime_short about
// 1 run in 10 at 1 ms, every run at 0.2 ms). At one priority a thread is never preempted by
// another of its process, so none can spin on a holder that cannot run.
#pragma once

#include <pthread.h>

#include <string>
#include <vector>

#include "config/experiment.hpp"

namespace pam::services {

struct RealtimeState {
  bool memory_locked = false;
  bool fifo = false;
  std::vector<int> cpus;  // empty: not pinned
};

// Whose settings: the plant's (plant.*: pam-plant, pam-rig-emulator) or the controller's
// (controller.*, each as plant.* unless set).
enum class LoopRole { Plant, Controller };

// For a realtime clock (plant.clock realtime) only; does nothing in lockstep.
RealtimeState enter_realtime(const config::Experiment& e, const char* who, LoopRole role = LoopRole::Plant);
// pam-memory, pam-monitor: off the loop's CPUs (plant.realtime_cpus and controller.realtime_cpus,
// when they leave any); realtime only.
void keep_off_realtime_cpus(const config::Experiment& e, const char* who);
// The kernel's DAMON access monitors that are on (/sys/kernel/mm/damon/admin/kdamonds/N/state),
// as one warning, or "" when none is: each of their samplings (every sample_us, 500 ms on the VMs
// this was measured on) walks the page tables of every process, and on a virtual machine stalls
// the loop's CPUs for 1-3 ms (tests/README.md, "Real time": at 0.5 ms the plant's watchdog tripped
// every 0.5 s with it on, never with it off). `root` is the sysfs root (tests pass a folder).
std::string damon_warning(const std::string& root = "/sys");

// The CPUs of the loop (plant.realtime_cpus and controller.realtime_cpus), sorted, each once.
std::vector<int> loop_cpus(const config::Experiment& e, int online);

// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT): a normal-priority thread that holds it
// runs at the waiting real-time thread's priority until it lets go (no priority inversion).
class PiMutex {
 public:
  PiMutex();
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock();
  void unlock();

 private:
  pthread_mutex_t m_;
};

}  // namespace pam::services
