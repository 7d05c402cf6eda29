#pragma once
// Allocation counting for the "does not allocate" tests (the servo tick and the delay line,
// docs/ARCHITECTURE.md). Linking tests/support/counting_new.cc into a test executable replaces the
// global operator new with one that counts: the only way to see every allocation, the standard
// library's included. One separate executable per such test, so nothing else is affected.

namespace hvss::testing {

// Allocations through operator new since the process started.
long allocation_count();

}  // namespace hvss::testing
