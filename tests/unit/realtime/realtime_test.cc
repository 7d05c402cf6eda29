// common/realtime/realtime.h: the request and report logic on a fake OS (grants, refusals, the
// order of the calls, what is undone), then the real calls on this machine: whichever way the
// kernel decides (FIFO where the process may, SCHED_OTHER where it may not), the report says what
// the thread got, a FIFO thread runs under a finite RLIMIT_RTTIME, a thread it creates is normal,
// and a FIFO thread that never blocks is demoted by the cap.

#include "common/realtime/realtime.h"

#include "client/device/simulated_phantom.h"
#include "client/servo/servo_loop.h"

#include <gtest/gtest.h>
#include <linux/capability.h>
#include <nlohmann/json.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace {

using hvss::realtime::Report;
using hvss::realtime::Request;
using hvss::realtime::ScopedRealtime;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// Records every call; each result is set by the test.
class FakeSystem final : public hvss::realtime::System {
 public:
  std::vector<std::string> calls;
  rlimit rttime{RLIM_INFINITY, RLIM_INFINITY}, rtprio{0, 0}, memlock{RLIM_INFINITY, RLIM_INFINITY};
  bool cap_sys_nice = true, cap_ipc_lock = true;
  int fifo_error = 0, rlimit_error = 0, lock_error = 0;
  int max_fifo_priority = 99;  // above it: EPERM (an RLIMIT_RTPRIO without CAP_SYS_NICE)
  int policy = SCHED_OTHER, priority = 0, last_flags = 0;
  bool locked = false;
  cpu_set_t affinity{};
  std::size_t prefaulted = 0;

  FakeSystem() {
    CPU_ZERO(&affinity);
    CPU_SET(0, &affinity);
    CPU_SET(1, &affinity);
  }

  int get_rlimit(int resource, rlimit& out) override {
    out = resource == RLIMIT_RTTIME ? rttime : resource == RLIMIT_RTPRIO ? rtprio : memlock;
    return 0;
  }
  int set_rlimit(int resource, const rlimit& value) override {
    calls.push_back(resource == RLIMIT_RTTIME ? "set_rttime" : "set_rlimit");
    if (rlimit_error != 0) return rlimit_error;
    if (resource == RLIMIT_RTTIME) rttime = value;
    return 0;
  }
  bool has_capability(int capability) override {
    return capability == CAP_SYS_NICE ? cap_sys_nice : capability == CAP_IPC_LOCK && cap_ipc_lock;
  }
  int set_scheduler(int p, int prio) override {
    const int base = p & ~SCHED_RESET_ON_FORK;
    calls.push_back(base == SCHED_FIFO ? "fifo " + std::to_string(prio) : "other");
    if (base == SCHED_FIFO && (fifo_error != 0 || prio > max_fifo_priority))
      return fifo_error != 0 ? fifo_error : EPERM;
    policy = base;
    priority = prio;
    last_flags = p & SCHED_RESET_ON_FORK;
    return 0;
  }
  int scheduler() override { return policy; }
  int get_affinity(cpu_set_t& out) override {
    out = affinity;
    return 0;
  }
  int set_affinity(const cpu_set_t& set) override {
    calls.push_back("affinity " + std::to_string(CPU_COUNT(&set)));
    affinity = set;
    return 0;
  }
  int lock_memory() override {
    calls.push_back("lock");
    if (lock_error != 0) return lock_error;
    locked = true;
    return 0;
  }
  std::uint64_t mapped = 1u << 30, physical = std::uint64_t{24} << 30;
  std::uint64_t mapped_bytes() override { return mapped; }
  std::uint64_t physical_bytes() override { return physical; }
  int unlock_memory() override {
    calls.push_back("unlock");
    locked = false;
    return 0;
  }
  void prefault_stack(std::size_t bytes) override {
    calls.push_back("prefault");
    prefaulted = bytes;
  }
  int install_demotion_handler() override {
    calls.push_back("handler");
    return 0;
  }

  std::size_t index(const std::string& call) const {
    for (std::size_t i = 0; i < calls.size(); ++i)
      if (calls[i].rfind(call, 0) == 0) return i;
    return calls.size();
  }
};

Request servo(int priority = 80) {
  return {.priority = priority, .rttime = hvss::realtime::kServoRttime};
}

TEST(RealtimeRequest, GrantedFifoIsCappedLockedAndPrefaultedBeforeTheSwitch) {
  FakeSystem os;
  {
    ScopedRealtime rt(servo(), "servo thread", os);
    const Report& r = rt.report();
    EXPECT_TRUE(r.fifo());
    EXPECT_EQ(r.priority, 80);
    EXPECT_TRUE(r.memory_locked);
    EXPECT_TRUE(r.stack_prefaulted);
    EXPECT_EQ(r.cpu, -1);
    EXPECT_TRUE(r.refused.empty()) << joined(r.refused);
    EXPECT_EQ(r.rttime.soft_us, hvss::realtime::kServoRttime.soft_us);
    EXPECT_EQ(r.rttime.hard_us, hvss::realtime::kServoRttime.hard_us);
    // The cap is in force before the thread is FIFO, and so are the lock and the stack.
    EXPECT_EQ(os.rttime.rlim_cur, hvss::realtime::kServoRttime.soft_us);
    EXPECT_EQ(os.rttime.rlim_max, hvss::realtime::kServoRttime.hard_us);
    EXPECT_LT(os.index("set_rttime"), os.index("fifo"));
    EXPECT_LT(os.index("handler"), os.index("fifo"));
    EXPECT_LT(os.index("lock"), os.index("fifo"));
    EXPECT_LT(os.index("prefault"), os.index("fifo"));
    EXPECT_EQ(os.prefaulted, Request{}.stack_bytes);
    EXPECT_EQ(os.last_flags, SCHED_RESET_ON_FORK);  // threads it creates start normal
    EXPECT_FALSE(rt.final_report().demoted);
    EXPECT_TRUE(contains(hvss::realtime::describe(r), "got SCHED_FIFO 80, memory locked"));
  }
  // Restored on the way out.
  EXPECT_EQ(os.policy, SCHED_OTHER);
  EXPECT_FALSE(os.locked);
  EXPECT_EQ(os.rttime.rlim_cur, RLIM_INFINITY);
}

TEST(RealtimeRequest, NoCapabilityAndNoRtprioRunsAsANormalThreadAndSaysWhy) {
  FakeSystem os;
  os.cap_sys_nice = false;
  os.max_fifo_priority = 0;  // RLIMIT_RTPRIO 0
  ScopedRealtime rt(servo(), "servo thread", os);
  const Report& r = rt.report();
  EXPECT_FALSE(r.fifo());
  EXPECT_EQ(r.policy, "SCHED_OTHER");
  EXPECT_EQ(r.priority, 0);
  EXPECT_FALSE(r.memory_locked);  // undone: everything as without a request
  EXPECT_FALSE(os.locked);
  EXPECT_EQ(os.rttime.rlim_cur, RLIM_INFINITY);  // the cap is undone too
  ASSERT_EQ(r.refused.size(), 1u);
  EXPECT_TRUE(contains(r.refused[0], "Operation not permitted")) << r.refused[0];
  EXPECT_TRUE(contains(r.refused[0], "no CAP_SYS_NICE, RLIMIT_RTPRIO 0")) << r.refused[0];
  const std::string line = hvss::realtime::describe(r);
  EXPECT_TRUE(contains(line, "asked SCHED_FIFO 80, memory locked")) << line;
  EXPECT_TRUE(contains(line, "got SCHED_OTHER, memory not locked")) << line;
  EXPECT_TRUE(contains(line, "running as a normal thread")) << line;
  const auto j = hvss::realtime::report_json(r);
  EXPECT_EQ(j["policy"], "SCHED_OTHER");
  EXPECT_EQ(j["requested_priority"], 80);
  EXPECT_FALSE(j["memory_locked"].get<bool>());
  EXPECT_TRUE(j["rttime_us"].is_null());
  EXPECT_EQ(j["refused"].size(), 1u);
}

TEST(RealtimeRequest, RtprioBelowTheAskedPriorityGivesTheHighestAllowed) {
  FakeSystem os;
  os.cap_sys_nice = false;
  os.rtprio = {40, 40};
  os.max_fifo_priority = 40;
  ScopedRealtime rt(servo(80), "servo thread", os);
  EXPECT_TRUE(rt.report().fifo());
  EXPECT_EQ(rt.report().priority, 40);
  ASSERT_EQ(rt.report().refused.size(), 1u);
  EXPECT_TRUE(contains(rt.report().refused[0], "RLIMIT_RTPRIO is 40")) << rt.report().refused[0];
}

TEST(RealtimeRequest, NoFifoWithoutAnRttimeCap) {
  FakeSystem os;
  os.rlimit_error = EPERM;  // none in force and none can be set
  ScopedRealtime rt(servo(), "servo thread", os);
  EXPECT_FALSE(rt.report().fifo());
  EXPECT_EQ(os.index("fifo"), os.calls.size()) << "set_scheduler(FIFO) must not be called";
  ASSERT_FALSE(rt.report().refused.empty());
  EXPECT_TRUE(contains(rt.report().refused[0], "RLIMIT_RTTIME")) << rt.report().refused[0];
}

TEST(RealtimeRequest, AStricterCapInForceIsKept) {
  FakeSystem os;
  os.rttime = {10'000, 20'000};  // e.g. a service's LimitRTTIME=10ms:20ms
  ScopedRealtime rt(servo(), "servo thread", os);
  EXPECT_TRUE(rt.report().fifo());
  EXPECT_EQ(rt.report().rttime.soft_us, 10'000u);
  EXPECT_EQ(rt.report().rttime.hard_us, 20'000u);
}

TEST(RealtimeRequest, AFiniteMemlockLimitIsNotLockedButFifoGoesOn) {
  FakeSystem os;
  os.memlock = {8u << 20, 8u << 20};
  os.cap_ipc_lock = false;
  ScopedRealtime rt(servo(), "servo thread", os);
  EXPECT_TRUE(rt.report().fifo());
  EXPECT_FALSE(rt.report().memory_locked);
  EXPECT_EQ(os.index("lock"), os.calls.size()) << "mlockall must not be called";
  ASSERT_EQ(rt.report().refused.size(), 1u);
  EXPECT_TRUE(contains(rt.report().refused[0], "RLIMIT_MEMLOCK")) << rt.report().refused[0];
}

// A sanitizer's shadow reservation (terabytes of address space): locking it would populate it.
TEST(RealtimeRequest, AProcessMappingMoreThanTheMachinesRamIsNotLocked) {
  FakeSystem os;
  os.mapped = std::uint64_t{20} << 40;  // ASan's 20 TiB
  ScopedRealtime rt(servo(), "servo thread", os);
  EXPECT_TRUE(rt.report().fifo());
  EXPECT_FALSE(rt.report().memory_locked);
  EXPECT_EQ(os.index("lock"), os.calls.size()) << "mlockall must not be called";
  ASSERT_EQ(rt.report().refused.size(), 1u);
  EXPECT_TRUE(contains(rt.report().refused[0], "the process maps")) << rt.report().refused[0];
}

TEST(RealtimeRequest, PinsToAnAllowedCpuAndRefusesAnotherOne) {
  FakeSystem os;
  {
    Request r = servo();
    r.cpu = 1;
    ScopedRealtime rt(r, "servo thread", os);
    EXPECT_EQ(rt.report().cpu, 1);
    EXPECT_EQ(CPU_COUNT(&os.affinity), 1);
    EXPECT_TRUE(CPU_ISSET(1, &os.affinity));
  }
  EXPECT_EQ(CPU_COUNT(&os.affinity), 2);  // restored
  Request r = servo();
  r.cpu = 5;
  ScopedRealtime rt(r, "servo thread", os);
  EXPECT_EQ(rt.report().cpu, -1);
  EXPECT_TRUE(rt.report().fifo());
  ASSERT_EQ(rt.report().refused.size(), 1u);
  EXPECT_TRUE(contains(rt.report().refused[0], "not in the allowed set {0,1}"))
      << rt.report().refused[0];
}

TEST(RealtimeRequest, PriorityZeroIsOffAndTouchesNothing) {
  FakeSystem os;
  ScopedRealtime rt(servo(0), "servo thread", os);
  EXPECT_TRUE(os.calls.empty()) << joined(os.calls);
  EXPECT_FALSE(rt.report().fifo());
  EXPECT_TRUE(rt.report().refused.empty());
  EXPECT_TRUE(contains(hvss::realtime::describe(rt.report()), "off (--rt-priority 0)"));
}

TEST(RealtimeRequest, FinalReportSaysWhenTheCapDemotedTheThread) {
  FakeSystem os;
  ScopedRealtime rt(servo(), "servo thread", os);
  os.policy = SCHED_OTHER;  // what the SIGXCPU handler does
  EXPECT_TRUE(rt.final_report().demoted);
  EXPECT_TRUE(hvss::realtime::report_json(rt.final_report())["demoted"].get<bool>());
}

// ---- the real OS ----

int thread_policy() { return sched_getscheduler(0) & ~SCHED_RESET_ON_FORK; }

TEST(RealtimeOs, ReportMatchesWhatTheKernelGaveAndFifoRunsUnderACap) {
  std::thread([] {
    int child_policy = -1;
    {
      ScopedRealtime rt(servo(), "test thread");
      const Report& r = rt.report();
      EXPECT_EQ(r.fifo(), thread_policy() == SCHED_FIFO) << hvss::realtime::describe(r);
      if (r.fifo()) {
        rlimit cap{};
        ASSERT_EQ(getrlimit(RLIMIT_RTTIME, &cap), 0);
        EXPECT_NE(cap.rlim_cur, RLIM_INFINITY);
        EXPECT_NE(cap.rlim_max, RLIM_INFINITY);
        EXPECT_EQ(cap.rlim_cur, r.rttime.soft_us);
        EXPECT_EQ(r.priority, 80);
      } else {
        EXPECT_FALSE(r.refused.empty()) << "a refusal must say why";
      }
      std::thread([&] { child_policy = thread_policy(); }).join();
    }
    EXPECT_EQ(child_policy, SCHED_OTHER);     // SCHED_RESET_ON_FORK
    EXPECT_EQ(thread_policy(), SCHED_OTHER);  // restored
  }).join();
}

// The servo loop of the client under the servo thread's request, either way: it keeps its ticks
// and the report is the policy the loop ran with.
TEST(RealtimeOs, ShortServoRunReportsThePolicyEitherWay) {
  std::thread([] {
    hvss::device::SimulatedPhantom device({}, [](double) { return Eigen::Vector3d::Zero(); });
    hvss::servo::ServoLoop loop(device, {});
    ScopedRealtime rt(servo(), "servo thread");
    int policy_during_run = -1;
    hvss::servo::RunOptions options;
    options.duration_s = 0.1;
    const auto stats = hvss::servo::run(loop, options);
    policy_during_run = thread_policy();
    const Report r = rt.final_report();
    EXPECT_EQ(stats.ticks, 100u);
    EXPECT_EQ(r.fifo(), policy_during_run == SCHED_FIFO) << hvss::realtime::describe(r);
    EXPECT_FALSE(r.demoted);  // the loop sleeps every tick
    const auto j = hvss::realtime::report_json(r);
    EXPECT_TRUE(j["policy"] == "SCHED_FIFO" || j["policy"] == "SCHED_OTHER") << j.dump();
    EXPECT_EQ(j["requested_priority"], 80);
  }).join();
}

// A FIFO thread that never blocks: the RLIMIT_RTTIME soft limit's SIGXCPU demotes it.
TEST(RealtimeOs, ARunawayFifoThreadIsDemotedByTheCap) {
  std::string refused;  // empty: the thread got FIFO
  bool demoted = false;
  std::thread([&] {
    Request r = servo(10);
    r.lock_memory = false;
    r.rttime = {20'000, 2'000'000};
    ScopedRealtime rt(r, "test thread");
    if (!rt.report().fifo()) {
      refused = hvss::realtime::describe(rt.report());
      return;
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (thread_policy() == SCHED_FIFO && std::chrono::steady_clock::now() < until) {
    }
    demoted = rt.final_report().demoted;
  }).join();
  if (!refused.empty()) GTEST_SKIP() << refused;
  EXPECT_TRUE(demoted) << "still FIFO after 1 s without blocking";
}

}  // namespace
