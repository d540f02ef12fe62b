#pragma once
// Seeded random numbers whose sequences are identical on every platform and standard library
// (std:: distributions are implementation-defined, so Poise draws its own from mt19937_64).
#include <cstdint>
#include <random>
#include <string>

namespace poise {

/// the splitmix64 finaliser: a bijective scramble of 64 bits (seeding sub-streams from counters)
std::uint64_t mix64(std::uint64_t x);
/// splitmix64 of x: mix64(x + golden ratio increment)
std::uint64_t splitmix64(std::uint64_t x);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t next() { return engine_(); }
  /// uniform in [0, 1) with 53 random bits
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// standard normal (Box–Muller on two uniform draws)
  double normal();
  /// uniform integer in [0, n) without modulo bias
  std::uint64_t below(std::uint64_t n);
  /// an independent generator for a sub-task (e.g. one body, one shard)
  Rng derive(std::uint64_t stream);
  /// the engine's full state as text (mt19937_64's stream form), for checkpoints that resume exactly
  std::string state() const;
  /// restores a state() string; throws std::invalid_argument if it is not one
  void restore(const std::string& state);

 private:
  std::mt19937_64 engine_;
};

}  // namespace poise
