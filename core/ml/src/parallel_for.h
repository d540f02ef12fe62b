#pragma once
// A parallel loop over independent items on torch's own intra-op thread pool (OpenMP in Debian's LibTorch):
// a second pool of std::threads would compete with the OpenMP workers, which spin for a while after
// every network call (docs/performance.md). Items write only
// their own results, so nothing depends on the thread count. Private to core/ml (needs torch).
// at::parallel_for is inline: its loop runs on the pool only where the including file is compiled with
// OpenMP (poise_ml links OpenMP::OpenMP_CXX); without it every loop ran on one thread, silently.
#include <ATen/Parallel.h>

#include <algorithm>
#include <atomic>

namespace poise::ml {

template <class F>
void parallelFor(long count, int threads, F&& body) {
  if (threads <= 1 || count <= 1) {
    for (long i = 0; i < count; ++i) body(i);
    return;
  }
  // each thread takes the next item when it is done with one: the guidance's candidates differ in cost
  // (those far from the scene skip most queries), and equal halves would leave one thread idle
  std::atomic<long> next{0};
  at::parallel_for(0, std::min<long>(threads, count), 1, [&](std::int64_t, std::int64_t) {
    for (long i = next++; i < count; i = next++) body(i);
  });
}

}  // namespace poise::ml
