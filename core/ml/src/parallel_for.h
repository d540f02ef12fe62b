#pragma once
// A parallel loop over independent items on torch's own intra-op thread pool (OpenMP in Debian's LibTorch):
// a second pool of std::threads would compete with the OpenMP workers, which spin for a while after
// every network call (measured: 14 % of a guided sampling batch in libgomp's spin loop). Items write only
// their own results, so nothing depends on the thread count. Private to core/ml (needs torch).
// at::parallel_for is inline: its loop runs on the pool only where the including file is compiled with
// OpenMP (poise_ml links OpenMP::OpenMP_CXX); without it every loop ran on one thread, silently.
#include <ATen/Parallel.h>

#include <algorithm>

namespace poise::ml {

template <class F>
void parallelFor(long count, int threads, F&& body) {
  if (threads <= 1 || count <= 1) {
    for (long i = 0; i < count; ++i) body(i);
    return;
  }
  at::parallel_for(0, count, 1, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i) body(static_cast<long>(i));
  });
}

}  // namespace poise::ml
