#pragma once
// Happens-before edges that pass through Cyclone DDS, stated for ThreadSanitizer.
//
// Debian's libddsc is not built with -fsanitize=thread and synchronises its threads with its own
// atomics, so the tsan preset ignores what libddsc does (tests/tsan.supp, called_from_lib). That
// also hides the one hand-over hvss relies on: a reader's state is built on one thread, then a
// Cyclone thread calls the listener with it, and the reader is destroyed after
// dds_delete has waited for that call. These two functions state those edges; outside a TSan
// build they compile to nothing.

#if defined(__SANITIZE_THREAD__)
#define HVSS_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define HVSS_TSAN 1
#endif
#endif

#ifdef HVSS_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace hvss::transport {

// Everything this thread did before now happens before a later handoff_received(`token`).
inline void handoff_sent([[maybe_unused]] void* token) {
#ifdef HVSS_TSAN
  __tsan_release(token);
#endif
}

// This thread now sees everything done before handoff_sent(`token`).
inline void handoff_received([[maybe_unused]] void* token) {
#ifdef HVSS_TSAN
  __tsan_acquire(token);
#endif
}

}  // namespace hvss::transport
