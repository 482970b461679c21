#pragma once
// Independent, reproducible random streams for the trainer. Every random choice of a fit (the
// held-out split, each step's subsamples, search, random baselines and bootstrap) draws from its
// own std::mt19937_64 seeded by deriveSeed(seed, purpose, step), so that
//   - a step's result depends only on (seed, step), never on which thread ran it or in which
//     order the steps ran;
//   - changing one option (say, the number of random baseline subsets) does not change the
//     draws of another purpose (the searched subset).
// The mixing is SplitMix64 (Steele, Lea, Flood 2014), a bijection with good avalanche, so nearby
// seeds and step numbers give unrelated streams.
//
// Draws go through uniformIndex and shuffleInPlace below rather than std::uniform_int_distribution
// and std::shuffle, whose algorithms the standard leaves to the library: a model trained with the
// same seed is then the same with any standard library, not just the same on one machine.
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace drcmpc {

inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

enum class SeedPurpose : std::uint64_t {
  HeldOutSplit = 1,
  LengthScaleSample = 2,
  SearchEvaluationSample = 3,
  Search = 4,
  RandomBaseline = 5,
  BootstrapContexts = 6,
  Bootstrap = 7,
};

inline std::uint64_t deriveSeed(std::uint64_t seed, SeedPurpose purpose, int step = 0) {
  return splitMix64(splitMix64(splitMix64(seed) ^ static_cast<std::uint64_t>(purpose)) ^
                    static_cast<std::uint64_t>(step));
}

inline std::mt19937_64 seededStream(std::uint64_t seed, SeedPurpose purpose, int step = 0) {
  return std::mt19937_64(deriveSeed(seed, purpose, step));
}

// Uniform in [0, n) (n >= 1): rejection of the top partial block, then modulo; exactly uniform.
inline std::uint64_t uniformIndex(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = UINT64_MAX - (UINT64_MAX % n + 1) % n;  // last accepted draw
  for (;;) {
    const std::uint64_t x = rng();
    if (x <= limit) return x % n;
  }
}

// Fisher-Yates.
template <typename T>
void shuffleInPlace(std::vector<T>& v, std::mt19937_64& rng) {
  for (std::size_t k = v.size(); k > 1; --k) std::swap(v[k - 1], v[uniformIndex(rng, k)]);
}

// The first `count` entries of a uniformly random permutation of 0..n-1 (count <= n), by a
// partial Fisher-Yates over an index vector.
inline std::vector<int> sampleWithoutReplacement(int n, int count, std::mt19937_64& rng) {
  std::vector<int> idx(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) idx[static_cast<std::size_t>(k)] = k;
  for (int k = 0; k < count; ++k) {
    const auto j =
        static_cast<std::size_t>(k) + uniformIndex(rng, static_cast<std::uint64_t>(n - k));
    std::swap(idx[static_cast<std::size_t>(k)], idx[j]);
  }
  idx.resize(static_cast<std::size_t>(count));
  return idx;
}

}  // namespace drcmpc
