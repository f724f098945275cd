#pragma once
// Baked irradiance on one face: a regular grid of RGB samples over the face's surface
// coordinates, interpolated bilinearly. Lighting in the synthetic scenes is static and
// Lambertian, so it is computed once per scene (with soft shadows and ambient occlusion) and
// looked up while rendering: shading costs one lookup per sample and is the same from every
// viewpoint, which is the brightness constancy a direct odometry relies on.

#include <vector>

#include <Eigen/Core>

#include "mgso/geometry/types.h"

namespace mgso::synth {

class ByteReader;
class ByteWriter;

class Lightmap {
 public:
  // An empty lightmap (emissive or non-existent faces); Sample() returns 1.
  Lightmap() = default;
  // Nodes spaced at most `spacing` apart over a face of extent `size` (metres). Without wrap,
  // the first and last nodes lie on the face's edges; with wrap (cylinder sides), u is
  // periodic with period size.x.
  Lightmap(const Vec2d& size, double spacing, bool wraps_u);

  bool empty() const { return values_.empty(); }
  int nu() const { return nu_; }
  int nv() const { return nv_; }
  // Surface coordinates of node (i, j).
  Vec2d NodeUv(int i, int j) const;
  Eigen::Array3f& at(int i, int j) { return values_[static_cast<std::size_t>(j) * nu_ + i]; }
  const Eigen::Array3f& at(int i, int j) const {
    return values_[static_cast<std::size_t>(j) * nu_ + i];
  }

  Eigen::Array3f Sample(const Vec2d& uv) const;

  // Replaces the nodes where valid is false by the mean of valid neighbours, growing inwards
  // until every node has a value (nodes buried inside other geometry). `valid` is [nv, nu].
  void FillInvalid(const std::vector<bool>& valid);
  // Smooths with the [1 2 1] / 4 kernel along both axes (removes sampling noise of the bake).
  void Smooth();
  void Scale(float factor);

  // The whole grid, for the render cache (byte_stream.h); Read fails on a short or
  // inconsistent record.
  void Write(ByteWriter& out) const;
  static bool Read(ByteReader& in, Lightmap* map);

 private:
  int nu_ = 0;
  int nv_ = 0;
  bool wraps_u_ = false;
  Vec2d size_ = Vec2d::Zero();
  Vec2d step_ = Vec2d::Zero();
  std::vector<Eigen::Array3f> values_;
};

}  // namespace mgso::synth
