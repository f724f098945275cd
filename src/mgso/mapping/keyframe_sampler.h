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
// Deterministic for a given seed and sequence of calls (SplitMix64, own Fisher-Yates).

#include <cstdint>
#include <map>
#include <vector>

#include "mgso/util/random.h"

namespace mgso::mapping {

class TimesOfUseSampler {
 public:
  explicit TimesOfUseSampler(std::uint64_t seed) : rng_(seed) {}

  // A new keyframe with `uses` credit (≥ 0). Adding a known id only adds the credit.
  void Add(int keyframe_id, int uses);
  // Extra credit for a known keyframe (e.g. a loop closure's +2 in Photo-SLAM).
  void AddUses(int keyframe_id, int uses);

  // The keyframe to train next (requires !empty()); counts the use.
  int Next();

  bool empty() const { return entries_.empty(); }
  int size() const { return static_cast<int>(entries_.size()); }
  bool Contains(int keyframe_id) const { return index_.count(keyframe_id) > 0; }
  int RemainingUses(int keyframe_id) const;  // 0 for an unknown id
  int TimesUsed(int keyframe_id) const;      // 0 for an unknown id
  // Rounds that found no credit and gave every keyframe one more use.
  int refills() const { return refills_; }

 private:
  struct Entry {
    int keyframe_id = 0;
    int remaining = 0;  // credit of uses
    int used = 0;       // times drawn
  };

  void Reshuffle();
  // Walks the order from the current position to the next entry with credit; -1 if a
  // whole round finds none.
  int NextWithCredit();

  std::vector<Entry> entries_;  // in insertion order
  std::map<int, int> index_;    // keyframe id → entries_ index
  std::vector<int> order_;      // shuffled entries_ indices
  int position_ = -1;           // order_ index of the last draw
  bool order_stale_ = true;
  SplitMix64 rng_;
  int refills_ = 0;
};

}  // namespace mgso::mapping
