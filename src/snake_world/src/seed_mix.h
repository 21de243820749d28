/**
 * @file seed_mix.h
 * @brief Internal to the snake_world library: the seed mixer of the simulated sensors' noise streams.  Not installed.
 */
#ifndef SNAKE_WORLD_SRC_SEED_MIX_H
#define SNAKE_WORLD_SRC_SEED_MIX_H

#include <cstdint>

namespace snake_world {

/// @brief splitmix64 finaliser: decorrelates (seed, frame, row) into independent stream seeds.
inline std::uint64_t mixSeed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace snake_world

#endif  // SNAKE_WORLD_SRC_SEED_MIX_H
