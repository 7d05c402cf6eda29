#include "common/realtime/realtime.h"

#include <linux/capability.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <alloca.h>
#include <pthread.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <utility>

namespace hvss::realtime {
namespace {

// SIGXCPU from RLIMIT_RTTIME's soft limit reaches the thread that ran over it (the kernel
// signals the process from that thread, which is running and does not block SIGXCPU): it goes
// back to SCHED_OTHER. One system call, no state: safe in signal context.
void demote_calling_thread(int) {
  const sched_param normal{};
  sched_setscheduler(0, SCHED_OTHER, &normal);
}

class OsSystem final : public System {
 public:
  int get_rlimit(int resource, rlimit& out) override {
    return getrlimit(static_cast<__rlimit_resource_t>(resource), &out) == 0 ? 0 : errno;
  }
  int set_rlimit(int resource, const rlimit& value) override {
    return setrlimit(static_cast<__rlimit_resource_t>(resource), &value) == 0 ? 0 : errno;
  }
  bool has_capability(int capability) override {
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct data[2]{};
    if (syscall(SYS_capget, &header, data) != 0) return false;
    const auto word = static_cast<std::size_t>(capability / 32);
    return word < 2 && (data[word].effective >> (capability % 32) & 1u) != 0;
  }
  int set_scheduler(int policy, int priority) override {
    const sched_param p{.sched_priority = priority};
    return sched_setscheduler(0, policy, &p) == 0 ? 0 : errno;  // 0: the calling thread
  }
  int scheduler() override {
    const int p = sched_getscheduler(0);
    return p < 0 ? SCHED_OTHER : (p & ~SCHED_RESET_ON_FORK);
  }
  int get_affinity(cpu_set_t& out) override {
    return pthread_getaffinity_np(pthread_self(), sizeof out, &out);
  }
  int set_affinity(const cpu_set_t& set) override {
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  int lock_memory() override { return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; }
  std::uint64_t mapped_bytes() override {
    std::ifstream status("/proc/self/status");
    std::string key;
    std::uint64_t kb = 0;
    while (status >> key) {
      if (key == "VmSize:" && status >> kb) return kb * 1024;
      status.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    }
    return UINT64_MAX;  // unknown: treated as too large to lock
  }
  std::uint64_t physical_bytes() override {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0
               ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(size)
               : 0;
  }
  int unlock_memory() override { return munlockall() == 0 ? 0 : errno; }
  // Touches every page of `bytes` below the current frame; with the memory locked the pages stay.
  [[gnu::noinline]] void prefault_stack(std::size_t bytes) override {
    auto* p = static_cast<unsigned char*>(alloca(bytes));
    std::memset(p, 0, bytes);
    asm volatile("" : : "r"(p) : "memory");  // the writes are not dead
  }
  int install_demotion_handler() override {
    struct sigaction current {};
    if (sigaction(SIGXCPU, nullptr, &current) != 0) return errno;
    if (current.sa_handler == demote_calling_thread) return 0;
    if (current.sa_handler != SIG_DFL) return EEXIST;  // someone else's: leave it
    struct sigaction demote {};
    demote.sa_handler = demote_calling_thread;
    demote.sa_flags = SA_RESTART;
    sigemptyset(&demote.sa_mask);
    return sigaction(SIGXCPU, &demote, nullptr) == 0 ? 0 : errno;
  }
};

std::string error_text(int err) { return std::strerror(err); }

std::string limit_text(rlim_t v) {
  return v == RLIM_INFINITY ? std::string("unlimited") : std::to_string(v);
}

std::string ms(std::uint64_t us) {
  return us % 1000 == 0 ? std::to_string(us / 1000) + " ms" : std::to_string(us) + " us";
}

std::string cpu_list(const cpu_set_t& set) {
  std::string s;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    if (!s.empty()) s += ',';
    s += std::to_string(c);
  }
  return s.empty() ? std::string("none") : s;
}

std::string asked_text(const Request& r) {
  std::string s = r.priority > 0 ? "SCHED_FIFO " + std::to_string(r.priority) : "SCHED_OTHER";
  if (r.priority > 0) s += r.lock_memory ? ", memory locked" : ", memory not locked";
  s += r.cpu >= 0 ? ", CPU " + std::to_string(r.cpu) : ", no CPU pin";
  return s;
}

std::string got_text(const Report& r) {
  std::string s = r.fifo() ? "SCHED_FIFO " + std::to_string(r.priority) : r.policy;
  s += r.memory_locked ? ", memory locked" : ", memory not locked";
  s += r.cpu >= 0 ? ", CPU " + std::to_string(r.cpu) : ", no CPU pin";
  if (r.fifo()) s += ", RLIMIT_RTTIME " + ms(r.rttime.soft_us) + " / " + ms(r.rttime.hard_us);
  return s;
}

}  // namespace

std::unique_ptr<System> os_system() { return std::make_unique<OsSystem>(); }

ScopedRealtime::ScopedRealtime(const Request& request, std::string thread)
    : owned_(os_system()), sys_(*owned_) {
  report_.asked = request;
  report_.thread = std::move(thread);
  apply();
}

ScopedRealtime::ScopedRealtime(const Request& request, std::string thread, System& system)
    : sys_(system) {
  report_.asked = request;
  report_.thread = std::move(thread);
  apply();
}

ScopedRealtime::~ScopedRealtime() {
  if (report_.fifo()) sys_.set_scheduler(SCHED_OTHER, 0);
  if (report_.memory_locked) sys_.unlock_memory();
  if (restore_affinity_) sys_.set_affinity(previous_affinity_);
  // Raising a lowered hard limit needs CAP_SYS_RESOURCE; without it the cap stays (it only ever
  // applies to real-time threads).
  if (restore_rttime_) sys_.set_rlimit(RLIMIT_RTTIME, previous_rttime_);
}

Report ScopedRealtime::final_report() const {
  Report r = report_;
  r.demoted = r.fifo() && sys_.scheduler() != SCHED_FIFO;
  return r;
}

void ScopedRealtime::apply() {
  const Request& asked = report_.asked;
  if (asked.priority < 0 || asked.priority > 99) {
    report_.refused.push_back("priority " + std::to_string(asked.priority) +
                              " is outside SCHED_FIFO's 1..99 (0: off)");
    return;
  }
  if (asked.cpu >= 0) pin();
  if (asked.priority == 0) return;

  if (asked.lock_memory) {
    rlimit memlock{};
    sys_.get_rlimit(RLIMIT_MEMLOCK, memlock);
    const std::uint64_t mapped = sys_.mapped_bytes(), ram = sys_.physical_bytes();
    if (memlock.rlim_cur != RLIM_INFINITY && !sys_.has_capability(CAP_IPC_LOCK)) {
      report_.refused.push_back("memory lock: RLIMIT_MEMLOCK is " + limit_text(memlock.rlim_cur) +
                                " bytes and no CAP_IPC_LOCK (with a finite limit, "
                                "MCL_FUTURE would make allocations past it fail)");
    } else if (mapped >= ram) {
      report_.refused.push_back("memory lock: the process maps " + std::to_string(mapped >> 20) +
                                " MiB, the machine has " + std::to_string(ram >> 20) +
                                " MiB (MCL_CURRENT would populate it all; a sanitizer build?)");
    } else if (const int err = sys_.lock_memory(); err != 0) {
      report_.refused.push_back("mlockall(MCL_CURRENT | MCL_FUTURE): " + error_text(err));
    } else {
      report_.memory_locked = true;
    }
  }
  sys_.prefault_stack(asked.stack_bytes);
  report_.stack_prefaulted = true;

  if (cap_rttime()) switch_to_fifo();
  if (!report_.fifo() && report_.memory_locked) {
    sys_.unlock_memory();  // no FIFO: everything as without a request
    report_.memory_locked = false;
  }
}

void ScopedRealtime::pin() {
  const int cpu = report_.asked.cpu;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (const int err = sys_.get_affinity(allowed); err != 0) {
    report_.refused.push_back("CPU " + std::to_string(cpu) + ": " + error_text(err));
    return;
  }
  if (cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) {
    report_.refused.push_back("CPU " + std::to_string(cpu) + " is not in the allowed set {" +
                              cpu_list(allowed) + "}");
    return;
  }
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  if (const int err = sys_.set_affinity(one); err != 0) {
    report_.refused.push_back("CPU " + std::to_string(cpu) + ": " + error_text(err));
    return;
  }
  previous_affinity_ = allowed;
  restore_affinity_ = true;
  report_.cpu = cpu;
}

bool ScopedRealtime::cap_rttime() {
  const RttimeCap& want = report_.asked.rttime;
  rlimit current{RLIM_INFINITY, RLIM_INFINITY};
  sys_.get_rlimit(RLIMIT_RTTIME, current);
  // Never looser than a cap already in force (a service's LimitRTTIME=).
  rlimit cap{std::min<rlim_t>(want.soft_us, current.rlim_cur),
             std::min<rlim_t>(want.hard_us, current.rlim_max)};
  cap.rlim_cur = std::min(cap.rlim_cur, cap.rlim_max);
  if (cap.rlim_cur == 0 || cap.rlim_max == RLIM_INFINITY) {
    report_.refused.push_back("SCHED_FIFO: no finite RLIMIT_RTTIME cap asked for");
    return false;
  }
  if (const int err = sys_.set_rlimit(RLIMIT_RTTIME, cap); err != 0) {
    if (current.rlim_cur == RLIM_INFINITY || current.rlim_max == RLIM_INFINITY) {
      report_.refused.push_back("SCHED_FIFO: RLIMIT_RTTIME " + ms(cap.rlim_cur) + " / " +
                                ms(cap.rlim_max) + ": setrlimit: " + error_text(err) +
                                " (a FIFO thread never runs without a cap)");
      return false;
    }
    cap = current;  // the finite cap in force stays
  } else {
    previous_rttime_ = current;
    restore_rttime_ = true;
  }
  report_.rttime = {cap.rlim_cur, cap.rlim_max};
  if (const int err = sys_.install_demotion_handler(); err != 0 && err != EEXIST) {
    report_.refused.push_back("SIGXCPU demotion handler: " + error_text(err) +
                              " (the soft limit then ends the process)");
  }
  return true;
}

void ScopedRealtime::switch_to_fifo() {
  const int asked = report_.asked.priority;
  int priority = asked;
  int err = sys_.set_scheduler(SCHED_FIFO | SCHED_RESET_ON_FORK, priority);
  rlimit rtprio{0, 0};
  sys_.get_rlimit(RLIMIT_RTPRIO, rtprio);
  const bool nice_cap = sys_.has_capability(CAP_SYS_NICE);
  if (err == EPERM && !nice_cap && rtprio.rlim_cur >= 1 &&
      rtprio.rlim_cur < static_cast<rlim_t>(asked)) {
    // Unprivileged: RLIMIT_RTPRIO is the highest priority the kernel grants.
    priority = static_cast<int>(rtprio.rlim_cur);
    err = sys_.set_scheduler(SCHED_FIFO | SCHED_RESET_ON_FORK, priority);
    if (err == 0) {
      report_.refused.push_back("priority " + std::to_string(asked) + ": RLIMIT_RTPRIO is " +
                                std::to_string(priority) + " and no CAP_SYS_NICE, so " +
                                std::to_string(priority));
    }
  }
  if (err != 0) {
    std::string why =
        "sched_setscheduler(SCHED_FIFO, " + std::to_string(priority) + "): " + error_text(err);
    if (err == EPERM) {
      why += nice_cap ? " despite CAP_SYS_NICE (a seccomp filter such as systemd's "
                        "RestrictRealtime=, or a cgroup with no real-time runtime)"
                      : " (no CAP_SYS_NICE, RLIMIT_RTPRIO " + limit_text(rtprio.rlim_cur) + ")";
    }
    report_.refused.push_back(why);
    report_.rttime = {};
    if (restore_rttime_) {
      sys_.set_rlimit(RLIMIT_RTTIME, previous_rttime_);
      restore_rttime_ = false;
    }
    return;
  }
  report_.policy = policy_name(sys_.scheduler());
  report_.priority = report_.fifo() ? priority : 0;
}

std::string policy_name(int policy) {
  switch (policy & ~SCHED_RESET_ON_FORK) {
    case SCHED_OTHER:
      return "SCHED_OTHER";
    case SCHED_FIFO:
      return "SCHED_FIFO";
    case SCHED_RR:
      return "SCHED_RR";
    case SCHED_BATCH:
      return "SCHED_BATCH";
    case SCHED_IDLE:
      return "SCHED_IDLE";
    default:
      return "policy " + std::to_string(policy);
  }
}

std::string describe(const Report& r) {
  const std::string who = "real-time (" + r.thread + "): ";
  if (r.asked.priority == 0 && r.refused.empty())
    return who + "off (--rt-priority 0): " + got_text(r);
  std::string s = who + "asked " + asked_text(r.asked) + "; got " + got_text(r);
  if (r.refused.empty()) return s;
  s += "; because ";
  for (std::size_t i = 0; i < r.refused.size(); ++i) s += (i ? "; " : "") + r.refused[i];
  if (r.asked.priority > 0 && !r.fifo()) s += "; running as a normal thread";
  return s;
}

nlohmann::json report_json(const Report& r) {
  return {{"thread", r.thread},
          {"policy", r.policy},
          {"priority", r.priority},
          {"requested_priority", r.asked.priority},
          {"memory_locked", r.memory_locked},
          {"stack_prefaulted", r.stack_prefaulted},
          {"cpu", r.cpu >= 0 ? nlohmann::json(r.cpu) : nlohmann::json(nullptr)},
          {"requested_cpu", r.asked.cpu >= 0 ? nlohmann::json(r.asked.cpu) : nlohmann::json()},
          {"rttime_us", r.fifo()
                            ? nlohmann::json{{"soft", r.rttime.soft_us}, {"hard", r.rttime.hard_us}}
                            : nlohmann::json(nullptr)},
          {"refused", r.refused},
          {"demoted", r.demoted}};
}

void add_realtime_flags(CLI::App& app, Request& request, int default_priority,
                        const std::string& thread) {
  request.priority = default_priority;
  auto* g = app.add_option_group(
      "Real-time", "Scheduling of the " + thread + " (docs/PERFORMANCE.md#real-time-loops)");
  g->add_option("--rt-priority", request.priority,
                "SCHED_FIFO priority of the " + thread +
                    " with memory locked (0: off, a normal thread); refused where the process "
                    "may not (logged once, the run goes on)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  g->add_option("--cpu", request.cpu, "Pin the " + thread + " to this CPU (-1: no pin)")
      ->check(CLI::Range(-1, CPU_SETSIZE - 1))
      ->capture_default_str();
}

}  // namespace hvss::realtime
