// Seeded random numbers. Every random draw in fluidize goes through an Rng value that the caller
// owns, so runs are reproducible from the seed in the scenario.
#pragma once

#include <cstdint>
#include <random>

namespace fluidize {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace fluidize
