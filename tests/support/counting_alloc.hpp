// Counts every allocation in the test binary that links counting_alloc.cpp: the global operator
// new (all forms) and, on glibc, malloc/calloc/realloc (Eigen and C code allocate through malloc).
// For the tests that prove a real-time path allocates nothing (step_allocation_test.cpp,
// realtime_allocation_test.cpp).
#pragma once

namespace pam::test {

struct AllocationCounts {
  long news = 0;
  long mallocs = 0;
};
AllocationCounts allocation_counts();
// Whether malloc itself is counted (glibc); new always is.
bool counts_malloc();

}  // namespace pam::test
