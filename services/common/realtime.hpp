// Real-time set-up of the processes of a realtime loop (pam-plant, pam-controller,
// pam-rig-emulator), the way real-time Linux control is tuned, from the experiment (plant.*):
//   - plant.lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE) and a pre-faulted stack, so that no page
//     fault stalls the loop; only where the memory-lock limit allows it (root, or LimitMEMLOCK=infinity
//     in the systemd unit), since MCL_FUTURE under a finite limit would make later allocations fail;
//   - plant.realtime_cpus: the CPUs the process (and every thread it creates later) runs on;
//   - plant.realtime_priority: SCHED_FIFO at that priority (root, CAP_SYS_NICE or LimitRTPRIO);
//   - /dev/cpu_dma_latency held at 0 (no deep C-state between ticks) where it can be opened.
// Called first, before the DDS participant exists, so that Fast DDS's threads inherit all of it.
// Whatever is refused is said in one warning and the process goes on with normal scheduling: an
// experiment moves between machines, and the late counts in the final line show the cost.
// pam-memory and pam-monitor call keep_off_realtime_cpus(): the CPUs not in plant.realtime_cpus.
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

// For a realtime clock (plant.clock realtime) only; does nothing in lockstep.
RealtimeState enter_realtime(const config::Experiment& e, const char* who);
// The calling thread one step above the process's SCHED_FIFO priority (at most 99), when the
// process runs SCHED_FIFO: pam-plant's tick thread, so that it preempts Fast DDS's threads and the
// controller on the same CPU when its period is due. Does nothing otherwise.
void raise_this_thread_above_process();
// pam-memory, pam-monitor: off the loop's CPUs (when plant.realtime_cpus leaves any); realtime only.
void keep_off_realtime_cpus(const config::Experiment& e, const char* who);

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
