#include "poise/ml/parallel.h"

#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "parallel_for.h"

namespace poise::ml {

int parallelLoopThreads(int threads, long items) {
  at::set_num_threads(threads);
  std::vector<int> worker(static_cast<std::size_t>(std::max(0L, items)), -1);
  // items that take a while, as the sampler's do (a thread takes the next item when it is free: items of no
  // work at all could all go to the first thread before the second starts)
  parallelFor(items, threads, [&](long i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    worker[static_cast<std::size_t>(i)] = at::get_thread_num();
  });
  return static_cast<int>(std::set<int>(worker.begin(), worker.end()).size());
}

}  // namespace poise::ml
