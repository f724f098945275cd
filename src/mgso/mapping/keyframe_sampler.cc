#include "mgso/mapping/keyframe_sampler.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "mgso/util/error.h"

namespace mgso::mapping {

void TimesOfUseSampler::Add(int keyframe_id, int uses) {
  MGSO_CHECK(uses >= 0, "negative credit " << uses << " for keyframe " << keyframe_id);
  if (Contains(keyframe_id)) {
    AddUses(keyframe_id, uses);
    return;
  }
  index_.emplace(keyframe_id, size());
  entries_.push_back({keyframe_id, uses, 0});
  order_stale_ = true;
}

void TimesOfUseSampler::AddUses(int keyframe_id, int uses) {
  const auto it = index_.find(keyframe_id);
  MGSO_CHECK(it != index_.end(), "credit for unknown keyframe " << keyframe_id);
  entries_[static_cast<std::size_t>(it->second)].remaining += uses;
}

int TimesOfUseSampler::RemainingUses(int keyframe_id) const {
  const auto it = index_.find(keyframe_id);
  return it == index_.end() ? 0 : entries_[static_cast<std::size_t>(it->second)].remaining;
}

int TimesOfUseSampler::TimesUsed(int keyframe_id) const {
  const auto it = index_.find(keyframe_id);
  return it == index_.end() ? 0 : entries_[static_cast<std::size_t>(it->second)].used;
}

void TimesOfUseSampler::Reshuffle() {
  order_.resize(entries_.size());
  std::iota(order_.begin(), order_.end(), 0);
  for (std::size_t i = order_.size(); i > 1; --i) {
    std::swap(order_[i - 1], order_[rng_.Below(i)]);
  }
  position_ = -1;
  order_stale_ = false;
}

int TimesOfUseSampler::NextWithCredit() {
  const int n = size();
  for (int step = 0; step < n; ++step) {
    position_ = (position_ + 1) % n;
    const int entry = order_[static_cast<std::size_t>(position_)];
    if (entries_[static_cast<std::size_t>(entry)].remaining > 0) return entry;
  }
  return -1;
}

void TimesOfUseSampler::SetLoss(int keyframe_id, double loss) {
  const auto it = index_.find(keyframe_id);
  if (it != index_.end() && std::isfinite(loss) && loss >= 0.0) {
    entries_[static_cast<std::size_t>(it->second)].loss = loss;
  }
}

int TimesOfUseSampler::DrawByLoss() {
  double largest = 0.0;
  for (const Entry& e : entries_) largest = std::max(largest, e.loss);
  // No positive loss anywhere yet: uniform.
  const bool uniform = !(largest > 0.0);
  const auto weight = [&](const Entry& e) {
    return uniform ? 1.0 : (e.loss < 0.0 ? largest : e.loss);
  };
  double total = 0.0;
  for (const Entry& e : entries_) total += weight(e);
  double u = rng_.Uniform() * total;
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    u -= weight(entries_[k]);
    if (u < 0.0) return static_cast<int>(k);
  }
  return static_cast<int>(entries_.size()) - 1;  // rounding at the end of the sum
}

int TimesOfUseSampler::Next() {
  MGSO_CHECK(!empty(), "no keyframe to sample");
  if (order_stale_) Reshuffle();
  int entry = NextWithCredit();
  bool spends_credit = true;
  if (entry < 0) {
    ++refills_;
    if (refill_ == Refill::kLoss) {
      entry = DrawByLoss();  // a draw, not a use of credit
      spends_credit = false;
    } else {
      // A round without credit: one more use for everyone, and the walk goes on.
      for (Entry& e : entries_) ++e.remaining;
      entry = NextWithCredit();
    }
  }
  Entry& chosen = entries_[static_cast<std::size_t>(entry)];
  if (spends_credit) --chosen.remaining;
  ++chosen.used;
  return chosen.keyframe_id;
}

}  // namespace mgso::mapping
