// Deterministic parallel evaluation over variants with oneTBB: each index's result depends
// only on the index (never on which worker ran it or in what order), so a sweep gives the same
// outputs whatever the thread count.
#pragma once

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <cstddef>
#include <string>
#include <vector>

namespace genu {

// Runs fn(i) for i in [0, n) on `threads` workers (0 = all cores) and returns the results in
// index order. fn must not share mutable state between indices.
template <typename Fn>
auto ParallelMap(std::size_t n, int threads, Fn&& fn) -> std::vector<decltype(fn(std::size_t{}))> {
  std::vector<decltype(fn(std::size_t{}))> out(n);
  oneapi::tbb::task_arena arena(threads > 0 ? threads : oneapi::tbb::task_arena::automatic);
  arena.execute([&] {
    oneapi::tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { out[i] = fn(i); });
  });
  return out;
}

std::string TbbVersion();

}  // namespace genu
