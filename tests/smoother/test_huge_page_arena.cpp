// The incremental smoother's clique storage (core/src/huge_page_arena.hpp, internal).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <vector>

#include "huge_page_arena.hpp"

using strata::incremental::HugePageArena;

namespace {
struct Block {
  double* data;
  std::size_t capacity;
};
bool overlap(const Block& a, const Block& b) {
  return a.data < b.data + b.capacity && b.data < a.data + a.capacity;
}
}  // namespace

TEST_CASE("arena blocks are aligned, large enough, disjoint and writable") {
  HugePageArena arena;
  std::vector<Block> blocks;
  for (std::size_t n : {1, 7, 8, 1000, 123457, 5000000}) {  // the last is larger than a chunk
    Block b{nullptr, 0};
    b.data = arena.allocate(n, &b.capacity);
    REQUIRE(b.data != nullptr);
    CHECK(reinterpret_cast<std::uintptr_t>(b.data) % 64 == 0);
    CHECK(b.capacity >= n);
    CHECK(b.capacity < n + 8);  // 64-byte granules
    std::fill(b.data, b.data + b.capacity, static_cast<double>(n));
    blocks.push_back(b);
  }
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    CHECK(std::all_of(blocks[i].data, blocks[i].data + blocks[i].capacity,
                      [&](double x) { return x == blocks[i].data[0]; }));
    for (std::size_t k = i + 1; k < blocks.size(); ++k) CHECK_FALSE(overlap(blocks[i], blocks[k]));
  }
  CHECK(arena.mappedBytes() % (std::size_t{2} << 20) == 0);
}

TEST_CASE("a released block is reused, and free neighbours merge into one") {
  HugePageArena arena;
  std::size_t ca = 0, cb = 0, cc = 0;
  double* a = arena.allocate(1000, &ca);
  double* b = arena.allocate(1000, &cb);
  double* c = arena.allocate(1000, &cc);
  const std::size_t mapped = arena.mappedBytes();
  arena.release(b, cb);
  std::size_t cd = 0;
  CHECK(arena.allocate(900, &cd) == b);  // best fit: the hole b left, not the chunk's tail
  arena.release(b, cd);
  arena.release(a, ca);
  arena.release(c, cc);
  // a, b (with its leftover), c and the chunk's tail are one free block again.
  CHECK(arena.freeBlocks() == 1);
  CHECK(arena.freeBytes() == mapped);
  std::size_t ce = 0;
  CHECK(arena.allocate(2900, &ce) == a);
  CHECK(arena.mappedBytes() == mapped);
}

TEST_CASE("churn of mixed sizes keeps the arena's footprint near the high-water mark") {
  // Clique-like sizes (n² + n doubles for n up to 600), a bounded live set replaced at random:
  // after the first rounds the arena stops mapping memory.
  HugePageArena arena;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dim(6, 600);
  std::vector<Block> live;
  std::size_t live_doubles = 0, peak_live = 0, mapped_after_warmup = 0;
  for (int round = 0; round < 20000; ++round) {
    if (live.size() >= 200) {
      const std::size_t i = rng() % live.size();
      live_doubles -= live[i].capacity;
      arena.release(live[i].data, live[i].capacity);
      live[i] = live.back();
      live.pop_back();
    }
    const std::size_t n = static_cast<std::size_t>(dim(rng));
    Block b{nullptr, 0};
    b.data = arena.allocate(n * n + n, &b.capacity);
    b.data[0] = b.data[b.capacity - 1] = 1.0;
    live.push_back(b);
    live_doubles += b.capacity;
    peak_live = std::max(peak_live, live_doubles);
    if (round == 2000) mapped_after_warmup = arena.mappedBytes();
  }
  INFO("peak live " << peak_live * 8e-6 << " MB, mapped " << arena.mappedBytes() * 1e-6 << " MB");
  CHECK(static_cast<double>(arena.mappedBytes()) <=
        1.5 * static_cast<double>(peak_live * sizeof(double)) + 32e6);
  CHECK(arena.mappedBytes() <= mapped_after_warmup + (std::size_t{64} << 20));
  for (const Block& b : live) arena.release(b.data, b.capacity);
  CHECK(arena.freeBytes() == arena.mappedBytes());
}
