// Memory of this process, for the benchmarks that show it stays bounded over a long run.
#pragma once

#include <malloc.h>
#include <unistd.h>

#include <fstream>

namespace strata::benchmarks {

/// Resident set size (Linux /proc/self/statm), MiB: what the machine gives the process, including
/// freed memory the allocator keeps for reuse.
inline double residentMiB() {
  long pages_total = 0, pages_resident = 0;
  std::ifstream("/proc/self/statm") >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// Bytes allocated and not freed (glibc mallinfo2: arena blocks in use + mmapped blocks), MiB: what
/// the program holds, without the allocator's slack.
inline double heapInUseMiB() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / (1024.0 * 1024.0);
}

}  // namespace strata::benchmarks
