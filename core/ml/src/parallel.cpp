#include "poise/ml/parallel.h"

#include <set>
#include <vector>

#include "parallel_for.h"

namespace poise::ml {

int parallelLoopThreads(int threads, long items) {
  at::set_num_threads(threads);
  std::vector<int> worker(static_cast<std::size_t>(std::max(0L, items)), -1);
  parallelFor(items, threads, [&](long i) { worker[static_cast<std::size_t>(i)] = at::get_thread_num(); });
  return static_cast<int>(std::set<int>(worker.begin(), worker.end()).size());
}

}  // namespace poise::ml
