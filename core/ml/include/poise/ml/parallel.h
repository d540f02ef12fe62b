#pragma once
// The thread pool behind core/ml's parallel loops (sampling's observation, network and guidance passes,
// training's example preparation), seen from outside: a check that it really runs on several threads.

namespace poise::ml {

/// Sets torch's intra-op threads to `threads` and runs one parallel loop of `items` items as the sampler's
/// loops do; returns on how many distinct threads it ran (1 if the loop ran sequentially).
int parallelLoopThreads(int threads, long items);

}  // namespace poise::ml
