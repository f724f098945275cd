#pragma once
// The keyframe of each training iteration, by Photo-SLAM's times-of-use scheme
// (GaussianMapper::useOneRandomSlidingWindowKeyframe, Huang et al. 2024):
//
// - every keyframe holds a credit of uses; a new keyframe starts with
//   `new_keyframe_uses`, so it is trained before the old ones get another turn;
// - the keyframes are walked in a shuffled order (reshuffled whenever a keyframe joins),
//   and the next one with credit left is taken and its credit decremented;
// - when a whole round finds no credit anywhere, every keyframe gets one more use (a
//   "refill"), so with nothing new the sampler cycles through all keyframes uniformly.
//
// With Refill::kLoss a round without credit instead draws one keyframe with probability
// proportional to its last training loss (SetLoss; a keyframe without one weighs as the
// largest known): once the new keyframes have had their turns, the iterations go where the
// map is worst, not evenly.
//
// Deterministic for a given seed and sequence of calls (SplitMix64, own Fisher-Yates).

#include <cstdint>
#include <map>
#include <vector>

#include "mgso/util/random.h"

namespace mgso::mapping {

class TimesOfUseSampler {
 public:
  enum class Refill { kUniform, kLoss };
  explicit TimesOfUseSampler(std::uint64_t seed, Refill refill = Refill::kUniform)
      : rng_(seed), refill_(refill) {}

  // A new keyframe with `uses` credit (≥ 0). Adding a known id only adds the credit.
  void Add(int keyframe_id, int uses);
  // Extra credit for a known keyframe (e.g. a loop closure's +2 in Photo-SLAM).
  void AddUses(int keyframe_id, int uses);

  // The keyframe to train next (requires !empty()); counts the use.
  int Next();
  // The last training loss of a known keyframe (Refill::kLoss weighs by it).
  void SetLoss(int keyframe_id, double loss);

  bool empty() const { return entries_.empty(); }
  int size() const { return static_cast<int>(entries_.size()); }
  bool Contains(int keyframe_id) const { return index_.count(keyframe_id) > 0; }
  int RemainingUses(int keyframe_id) const;  // 0 for an unknown id
  int TimesUsed(int keyframe_id) const;      // 0 for an unknown id
  // Rounds that found no credit and gave every keyframe one more use (kUniform), or drew
  // one keyframe by its loss (kLoss).
  int refills() const { return refills_; }

 private:
  struct Entry {
    int keyframe_id = 0;
    int remaining = 0;   // credit of uses
    int used = 0;        // times drawn
    double loss = -1.0;  // last training loss; < 0: none yet
  };

  void Reshuffle();
  // Walks the order from the current position to the next entry with credit; -1 if a
  // whole round finds none.
  int NextWithCredit();
  // An entry drawn with probability ∝ its loss.
  int DrawByLoss();

  std::vector<Entry> entries_;  // in insertion order
  std::map<int, int> index_;    // keyframe id → entries_ index
  std::vector<int> order_;      // shuffled entries_ indices
  int position_ = -1;           // order_ index of the last draw
  bool order_stale_ = true;
  SplitMix64 rng_;
  Refill refill_;
  int refills_ = 0;
};

}  // namespace mgso::mapping
