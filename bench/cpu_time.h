// Thread CPU time, which the core benchmarks time with so that a shared machine's time slicing
// drops out (memory contention does not).
#pragma once

#include <ctime>

inline double cpu_seconds()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (double) t.tv_sec + 1e-9 * (double) t.tv_nsec;
}
