#pragma once
// Real-time scheduling of one loop thread: the client's servo thread and the server's simulation
// thread (docs/PERFORMANCE.md#real-time-loops). Every OS call of hvss's scheduling lives here.
//
// ScopedRealtime, constructed on the loop thread just before its loop, does in this order:
//   1. pins the thread to one CPU (Request::cpu >= 0);
//   2. locks the process's memory, mlockall(MCL_CURRENT | MCL_FUTURE), where locking cannot make
//      a later allocation fail: RLIMIT_MEMLOCK unlimited, or CAP_IPC_LOCK (with a finite limit,
//      MCL_FUTURE turns every allocation past it into ENOMEM); and only when the process maps
//      less than the machine's RAM (MCL_CURRENT populates every mapping: a sanitizer's shadow
//      reservation of terabytes would exhaust the machine);
//   3. pre-faults stack_bytes of the thread's stack, so the loop takes no page fault on it;
//   4. caps RLIMIT_RTTIME (soft, hard): after `soft` of CPU time without a blocking call the
//      kernel sends SIGXCPU, whose handler (installed here, one system call) demotes the thread
//      that ran away to SCHED_OTHER, so it cannot starve the machine and the session goes on as
//      a normal thread; after `hard` the kernel sends SIGKILL, the backstop;
//   5. switches to SCHED_FIFO | SCHED_RESET_ON_FORK at the requested priority, or at the highest
//      RLIMIT_RTPRIO allows below it. RESET_ON_FORK: a thread or process the loop thread creates
//      starts SCHED_OTHER, so DDS, trace and log threads stay normal whoever creates them.
// Steps 2-4 come before the switch: locking populates every mapping (tens of ms), which at FIFO
// would count against the cap. A FIFO thread is never left without a cap: when RLIMIT_RTTIME
// cannot be set and none is in force, the thread stays SCHED_OTHER.
//
// What is refused (no CAP_SYS_NICE and RLIMIT_RTPRIO 0, EPERM, a CPU outside the allowed set)
// is recorded in the Report with its reason, and that part is undone: with no FIFO the memory is
// unlocked again and the thread runs as it would without a request. The destructor, on the same
// thread, restores the policy, the lock, the affinity and (where permitted) RLIMIT_RTTIME.
//
// A loop run under FIFO must block every period (clock_nanosleep TIMER_ABSTIME): one that busy
// waits never resets the RLIMIT_RTTIME count and is demoted by it.

#include <nlohmann/json_fwd.hpp>

#include <sched.h>
#include <sys/resource.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hvss::realtime {

// Default priorities: the servo loop above the simulation, both below the kernel's own per-CPU
// threads (99) and the simulation below threaded interrupt handlers (50, PREEMPT_RT), which a
// device's USB or FireWire interrupts may need while the servo loop waits for them.
inline constexpr int kServoPriority = 80;
inline constexpr int kSimulationPriority = 40;

struct RttimeCap {
  std::uint64_t soft_us = 0;  // SIGXCPU (demotion) after this much CPU time without blocking
  std::uint64_t hard_us = 0;  // SIGKILL
};

// The servo thread works ~1 us of every 1 ms and sleeps: 50 ms without blocking is a fault.
inline constexpr RttimeCap kServoRttime{50'000, 200'000};
// A server step costs ~2 ms of its 4 ms period, a guarded retry a few times that; 250 ms without
// blocking means the scene cannot keep its rate at all (every step overruns).
inline constexpr RttimeCap kSimulationRttime{250'000, 1'000'000};

struct Request {
  int priority = 0;  // SCHED_FIFO priority 1..99; 0: no real-time scheduling (nor memory lock)
  int cpu = -1;      // pin to this CPU (also with priority 0); -1: no pin
  bool lock_memory = true;
  std::size_t stack_bytes = 256 * 1024;
  RttimeCap rttime = kServoRttime;
};

// What the thread got.
struct Report {
  Request asked;
  std::string thread;  // what the thread is, for the log line ("servo thread")
  std::string policy = "SCHED_OTHER";
  int priority = 0;  // the FIFO priority obtained; 0 with SCHED_OTHER
  bool memory_locked = false;
  bool stack_prefaulted = false;
  int cpu = -1;                      // the CPU pinned to; -1: not pinned
  RttimeCap rttime;                  // the cap in force while FIFO; 0/0: not FIFO
  std::vector<std::string> refused;  // each part asked for and not (fully) obtained, and why
  bool demoted = false;              // set at the end: RLIMIT_RTTIME's SIGXCPU demoted the thread

  bool fifo() const noexcept { return policy == "SCHED_FIFO"; }
};

// The OS calls, behind an interface so the request and report logic is testable with refusals.
// Every int result is 0 or an errno value; "thread" is the calling thread.
class System {
 public:
  virtual ~System() = default;
  virtual int get_rlimit(int resource, rlimit& out) = 0;
  virtual int set_rlimit(int resource, const rlimit& value) = 0;
  virtual bool has_capability(int capability) = 0;  // in the effective set (CAP_* of capability.h)
  virtual int set_scheduler(int policy,
                            int priority) = 0;         // thread; policy may carry RESET_ON_FORK
  virtual int scheduler() = 0;                         // thread's policy, without the flag
  virtual int get_affinity(cpu_set_t& out) = 0;        // thread
  virtual int set_affinity(const cpu_set_t& set) = 0;  // thread
  virtual int lock_memory() = 0;                       // mlockall(MCL_CURRENT | MCL_FUTURE)
  virtual std::uint64_t mapped_bytes() = 0;            // the process's virtual size (VmSize)
  virtual std::uint64_t physical_bytes() = 0;          // the machine's RAM
  virtual int unlock_memory() = 0;
  virtual void prefault_stack(std::size_t bytes) = 0;
  virtual int install_demotion_handler() = 0;  // SIGXCPU -> the receiving thread to SCHED_OTHER
};

// The real calls (Linux).
std::unique_ptr<System> os_system();

class ScopedRealtime {
 public:
  // Applies `request` to the calling thread with the real OS.
  ScopedRealtime(const Request& request, std::string thread);
  // The same with `system` (must outlive this), for tests.
  ScopedRealtime(const Request& request, std::string thread, System& system);
  ~ScopedRealtime();
  ScopedRealtime(const ScopedRealtime&) = delete;
  ScopedRealtime& operator=(const ScopedRealtime&) = delete;

  const Report& report() const noexcept { return report_; }
  // Calling thread (the one it was built on): the report with `demoted` filled in.
  Report final_report() const;

 private:
  void apply();
  void pin();
  bool cap_rttime();
  void switch_to_fifo();

  std::unique_ptr<System> owned_;
  System& sys_;
  Report report_;
  bool restore_affinity_ = false, restore_rttime_ = false;
  cpu_set_t previous_affinity_{};
  rlimit previous_rttime_{};
};

// "SCHED_FIFO", "SCHED_OTHER", ... for a SCHED_* value.
std::string policy_name(int policy);

// One log line: what was asked, what was obtained, and why not where it differs.
std::string describe(const Report& report);
// The summaries' "realtime" object.
nlohmann::json report_json(const Report& report);

// --rt-priority N (0: off; default `default_priority`) and --cpu N on `app`, into `request`.
void add_realtime_flags(CLI::App& app, Request& request, int default_priority,
                        const std::string& thread);

}  // namespace hvss::realtime
