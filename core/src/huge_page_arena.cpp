#include "huge_page_arena.hpp"

#include <iterator>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define STRATA_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define STRATA_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define STRATA_POISON(p, n) ((void)(p), (void)(n))
#define STRATA_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

namespace strata::incremental {

namespace {
constexpr std::size_t kGranule = 64;  // bytes: blocks stay cache-line aligned
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kChunk = std::size_t{32} << 20;  // a few per sphere2500-sized problem

std::size_t roundUp(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }
}  // namespace

HugePageArena::~HugePageArena() {
  for (const Chunk& c : chunks_) {
    STRATA_UNPOISON(c.base, c.bytes);
#if defined(__linux__)
    munmap(c.base, c.bytes);
#else
    ::operator delete (c.base, std::align_val_t{kHugePage});
#endif
  }
}

void HugePageArena::mapChunk(std::size_t at_least) {
  const std::size_t bytes = roundUp(at_least > kChunk ? at_least : kChunk, kHugePage);
#if defined(__linux__)
  // Over-map by a huge page and trim both ends, so that the chunk starts on a 2 MB boundary
  // (THP backs only aligned 2 MB ranges).
  const std::size_t span = bytes + kHugePage;
  void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  char* const start = static_cast<char*>(raw);
  char* const base = reinterpret_cast<char*>(roundUp(reinterpret_cast<std::size_t>(start), kHugePage));
  if (base > start) munmap(start, static_cast<std::size_t>(base - start));
  if (char* const end = base + bytes; end < start + span)
    munmap(end, static_cast<std::size_t>(start + span - end));
  madvise(base, bytes, MADV_HUGEPAGE);  // advice: where THP is off, ordinary pages serve
#else
  char* const base = static_cast<char*>(::operator new (bytes, std::align_val_t{kHugePage}));
#endif
  chunks_.push_back({base, bytes});
  mapped_ += bytes;
  STRATA_POISON(base, bytes);
  insertFree(base, bytes);
}

void HugePageArena::insertFree(char* p, std::size_t bytes) {
  // Merge with the free neighbours (chunks mapped side by side merge too: none is unmapped before
  // the arena goes).
  auto next = by_address_.lower_bound(p);
  if (next != by_address_.begin()) {
    auto prev = std::prev(next);
    if (prev->first + prev->second == p) {
      p = prev->first;
      bytes += prev->second;
      eraseFree(prev);
    }
  }
  if (next != by_address_.end() && p + bytes == next->first) {
    bytes += next->second;
    eraseFree(next);
  }
  by_address_.emplace(p, bytes);
  by_size_.emplace(bytes, p);
  free_ += bytes;
}

void HugePageArena::eraseFree(std::map<char*, std::size_t>::iterator it) {
  by_size_.erase({it->second, it->first});
  free_ -= it->second;
  by_address_.erase(it);
}

double* HugePageArena::allocate(std::size_t doubles, std::size_t* capacity) {
  const std::size_t bytes = roundUp(doubles == 0 ? 1 : doubles * sizeof(double), kGranule);
  auto fit = by_size_.lower_bound({bytes, nullptr});
  if (fit == by_size_.end()) {
    mapChunk(bytes);
    fit = by_size_.lower_bound({bytes, nullptr});
  }
  char* const p = fit->second;
  const std::size_t block = fit->first;
  eraseFree(by_address_.find(p));
  if (block > bytes) insertFree(p + bytes, block - bytes);
  STRATA_UNPOISON(p, bytes);
  *capacity = bytes / sizeof(double);
  return reinterpret_cast<double*>(p);
}

void HugePageArena::release(double* data, std::size_t capacity) {
  if (data == nullptr) return;
  char* const p = reinterpret_cast<char*>(data);
  const std::size_t bytes = capacity * sizeof(double);
  STRATA_POISON(p, bytes);
  insertFree(p, bytes);
}

}  // namespace strata::incremental
