#include "poise/ml/parallel.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>

#include "parallel_for.h"

namespace poise::ml {

int parallelLoopThreads(int threads, long items) {
  at::set_num_threads(threads);
  // a thread takes the next item when it is free, so items of no work could all go to the first thread
  // before the second starts: each item waits (up to 2 s) until as many threads as could run have taken
  // one — a loop that really runs on one thread just waits out the time
  const long expected = std::min<long>(threads, items);
  std::mutex m;
  std::set<int> seen;
  std::condition_variable all;
  parallelFor(items, threads, [&](long) {
    std::unique_lock<std::mutex> lock(m);
    seen.insert(at::get_thread_num());
    all.notify_all();
    all.wait_for(lock, std::chrono::seconds(2), [&] { return static_cast<long>(seen.size()) >= expected; });
  });
  return static_cast<int>(seen.size());
}

}  // namespace poise::ml
