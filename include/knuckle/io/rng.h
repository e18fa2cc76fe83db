// Seeded random source: every random draw in knuckle comes from one of these.
//
// xoshiro256** seeded through splitmix64, and a Marsaglia polar normal, both written out here
// rather than taken from <random>: the standard distributions are not specified bit for bit,
// so the same seed could give other plans under another standard library.
#pragma once

#include <cmath>
#include <cstdint>

namespace knuckle {

// The named streams of one seed, all in one place: Rng(Rng::derive(seed, streams::kX)). A new
// consumer of randomness takes a new number here, so no two draw the same sequence by accident;
// the two worlds' stiffness errors share one on purpose (kStiffnessDraws).
namespace streams {
constexpr uint64_t kPlanner = 1;                 // `plan`: what the MCTS imagines
// The stiffness errors a seed draws, in either world: the quasi-static world's executed steps and
// the MuJoCo plant's knuckles take the same draws (per action one per knuckle a step, per episode
// one per knuckle at the start), so a seed's runs in the two worlds meet the same knuckles.
constexpr uint64_t kStiffnessDraws = 2;
constexpr uint64_t kQuasiStaticWorld = kStiffnessDraws;  // `plan`: the executed steps' stiffness draws
constexpr uint64_t kPlant = kStiffnessDraws;             // the MuJoCo plant's stiffness errors
constexpr uint64_t kSensor = 4;                  // the joint-angle sensor's noise (either world)
constexpr uint64_t kGripperFingerPlanner = 5;    // the gripper's closed loop: finger k's MCTS seed is derived
                                                 // from seed with 5 + k (then 1000 + step as an episode's)
constexpr uint64_t kEpisodePlannerBase = 1000;   // `episode`: the MCTS of step k uses 1000 + k
constexpr uint64_t kRolloutCommonNumbers = 0xC0FFEE;  // inside the MCTS: the rollouts' common random numbers
constexpr uint64_t kGraspTestSeedSalt = 0x6A5B;  // `sweep --grasp-test`: XORed into the base seed
constexpr uint64_t kNoiseRowSeedSalt = 0x4E01;  // `sweep`'s noise rows: XORed into the base seed
constexpr uint64_t kRootParticles = 0x9A27;     // a root-sampled search's stiffness particles (root_sampling.h)
constexpr uint64_t kDesignSamples = 0xD5A0;     // `design`: a Latin hypercube's strata and points (design_study.h)
// `sweep`: trial i's seed is derive(base seed, i) (trials.cc), a stream per trial; a noise row's trial
// k is derive(base seed ^ kNoiseRowSeedSalt, (grasp, σ, k)), the same draws in every mode, gravity and world.
}  // namespace streams

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { reseed(seed); }

  // Independent streams from one user seed: Rng(derive(seed, stream_id)).
  static uint64_t derive(uint64_t seed, uint64_t stream) {
    uint64_t x = seed ^ (0x9E3779B97F4A7C15ull * (stream + 1));
    return splitmix(x);
  }

  void reseed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& s : s_) s = splitmix(x);
    has_spare_ = false;
  }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n), 0 < n < 2^31 (top 32 bits times n: bias below 2^-32 × n).
  int below(int n) { return static_cast<int>(((next() >> 32) * static_cast<uint64_t>(n)) >> 32); }

  // Standard normal N(0, 1), Marsaglia's polar method.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t splitmix(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace knuckle
