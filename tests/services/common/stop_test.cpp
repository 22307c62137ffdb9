// SIGTERM wakes a service's wait at once (services/common/service_main.hpp, WakeOnStop): the stop
// does not wait out the poll interval. A participant of its own on a domain of its own, no security.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <thread>

#include "services/common/service_main.hpp"

using namespace pam;
using Clock = std::chrono::steady_clock;

TEST(StopHandling, SigtermWakesAWaitingContextAndSetsTheStopFlag) {
  services::install_stop_handling();
  bus::DdsOptions o;
  o.domain = 73;
  bus::DdsContext ctx(o, "pam_stop_test");
  {
    // Without a stop, a wait lasts its timeout.
    const auto t0 = Clock::now();
    ctx.wait(0.3);
    EXPECT_GE(std::chrono::duration<double>(Clock::now() - t0).count(), 0.25);
  }
  services::WakeOnStop wake(ctx);
  std::thread signaller([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::raise(SIGTERM);  // the handler is installed: the process goes on
  });
  const auto t0 = Clock::now();
  ctx.wait(20.0);
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  signaller.join();
  EXPECT_TRUE(services::g_stop.load());
  EXPECT_LT(took, 10.0) << "the wait was not woken by SIGTERM";  // woken after ~0.1 s; a poll would be 20 s
  std::printf("SIGTERM 0.1 s into a 20 s wait: woken after %.3f s\n", took);
  services::g_stop = false;
}
