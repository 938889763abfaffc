// Storage for the incremental smoother's clique matrices: carved from large chunks backed by
// transparent huge pages, and kept for reuse instead of being handed back to the system.
#pragma once

#include <cstddef>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace strata::incremental {

/// A best-fit allocator over 2 MB-aligned chunks that the kernel is asked to back with
/// transparent huge pages (madvise MADV_HUGEPAGE; without THP they are ordinary pages). Freed
/// blocks are merged with their free neighbours and reused; chunks go back to the system only
/// when the arena is destroyed, so its footprint is the high-water mark of what was live plus
/// fragmentation.
///
/// Why not malloc: a re-eliminated clique's matrix is written from zero, and memory the allocator
/// gets afresh is page-faulted in on that first write. On this project's machines (a VM) a 4 KB
/// page fault costs ~9 µs and a 2 MB huge page one ~45 µs, i.e. 0.2 µs per 4 KB (~3 ms when the
/// host has not backed that memory yet); glibc hands large blocks back (munmap, heap trimming)
/// and takes them anew later. sphere2500's largest updates spent 6–14 ms of 12–24 ms of
/// elimination in the faults of 4–12 MB of new matrices.
class HugePageArena {
 public:
  HugePageArena() = default;
  HugePageArena(const HugePageArena&) = delete;
  HugePageArena& operator=(const HugePageArena&) = delete;
  ~HugePageArena();

  /// Uninitialised room for at least `doubles` doubles, 64-byte aligned; `*capacity` receives
  /// how many it holds (what release() must be given back). Throws std::bad_alloc when the
  /// system refuses a new chunk.
  double* allocate(std::size_t doubles, std::size_t* capacity);
  /// Returns a block from allocate() with its capacity.
  void release(double* data, std::size_t capacity);

  std::size_t mappedBytes() const { return mapped_; }  // taken from the system
  std::size_t freeBytes() const { return free_; }      // mapped and not allocated
  std::size_t freeBlocks() const { return by_address_.size(); }

 private:
  void insertFree(char* p, std::size_t bytes);
  void eraseFree(std::map<char*, std::size_t>::iterator it);
  void mapChunk(std::size_t at_least);

  struct Chunk {
    void* base;
    std::size_t bytes;
  };
  std::vector<Chunk> chunks_;
  std::map<char*, std::size_t> by_address_;          // free blocks: start → bytes
  std::set<std::pair<std::size_t, char*>> by_size_;  // the same, by (bytes, start): best fit
  std::size_t mapped_ = 0, free_ = 0;
};

}  // namespace strata::incremental
