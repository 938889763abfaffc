// Timing shared by the benchmarks that compare Strata with a reference in one run.
#pragma once

#include <time.h>

// Ceres' CHOLMOD runs OpenMP threads on large supernodes; ours does not (LinearSolverParams::
// cholmod_threads). For a one-core comparison, the reference runs with OpenMP regions inactive too.
extern "C" {
int omp_get_max_active_levels(void) __attribute__((weak));
void omp_set_max_active_levels(int) __attribute__((weak));
}

namespace strata::benchmarks {

/// CPU time of this thread: with every solver single-threaded it equals wall time on an idle
/// core, and it does not count time taken by other processes on a loaded machine.
inline double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// While alive, OpenMP parallel regions run on the calling thread only (a no-op without OpenMP).
class SingleThreadedOpenMP {
 public:
  SingleThreadedOpenMP() : levels_(omp_get_max_active_levels ? omp_get_max_active_levels() : 1) {
    if (omp_set_max_active_levels) omp_set_max_active_levels(0);
  }
  ~SingleThreadedOpenMP() {
    if (omp_set_max_active_levels) omp_set_max_active_levels(levels_);
  }
  SingleThreadedOpenMP(const SingleThreadedOpenMP&) = delete;
  SingleThreadedOpenMP& operator=(const SingleThreadedOpenMP&) = delete;

 private:
  int levels_;
};

}  // namespace strata::benchmarks
