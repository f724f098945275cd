#pragma once
// A synthetic sequence as an io::Dataset, rendered on demand without touching the disk: the
// same frames, poses, exposures, depth and calibration a written folder would give (the
// built-in default input, and the data of end-to-end tests).

#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/synth/sequence.h"

namespace mgso::synth {

class SyntheticDataset : public io::Dataset {
 public:
  // Validates the options (InputError) and builds the scene (seconds; `cache`: see
  // SequenceGenerator).
  explicit SyntheticDataset(const SynthOptions& options,
                            std::shared_ptr<const RenderCache> cache = nullptr);

  const io::SequenceInfo& info() const override { return info_; }
  std::optional<int> size() const override { return generator_.size(); }
  io::Frame ReadFrame(int index) override;
  const std::vector<io::TimedPose>& ground_truth() const override {
    return generator_.ground_truth();
  }
  std::optional<ImageF> ReadDepth(int index) override;
  std::optional<io::FrameMetadata> PeekFrame(int index) const override;

  const SequenceGenerator& generator() const { return generator_; }

 private:
  SequenceGenerator generator_;
  io::SequenceInfo info_;
  int cached_index_ = -1;  // the last rendered frame (ReadFrame then ReadDepth renders once)
  SynthFrame cached_;
};

}  // namespace mgso::synth
