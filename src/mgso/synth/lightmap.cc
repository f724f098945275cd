#include "mgso/synth/lightmap.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "mgso/synth/byte_stream.h"
#include "mgso/util/error.h"

namespace mgso::synth {

Lightmap::Lightmap(const Vec2d& size, double spacing, bool wraps_u)
    : wraps_u_(wraps_u), size_(size) {
  MGSO_CHECK(spacing > 0.0 && size.x() > 0.0 && size.y() > 0.0, "bad lightmap extent");
  nu_ = wraps_u ? std::max(3, static_cast<int>(std::ceil(size.x() / spacing)))
                : std::max(2, static_cast<int>(std::ceil(size.x() / spacing)) + 1);
  nv_ = std::max(2, static_cast<int>(std::ceil(size.y() / spacing)) + 1);
  step_ = Vec2d(size.x() / (wraps_u ? nu_ : nu_ - 1), size.y() / (nv_ - 1));
  values_.assign(static_cast<std::size_t>(nu_) * nv_, Eigen::Array3f::Ones());
}

Vec2d Lightmap::NodeUv(int i, int j) const { return Vec2d(i * step_.x(), j * step_.y()); }

Eigen::Array3f Lightmap::Sample(const Vec2d& uv) const {
  if (values_.empty()) return Eigen::Array3f::Ones();
  double x = uv.x() / step_.x();
  double y = std::clamp(uv.y() / step_.y(), 0.0, nv_ - 1.0);
  int x0 = 0;
  int x1 = 0;
  float fx = 0.0f;
  if (wraps_u_) {
    x -= std::floor(x / nu_) * nu_;
    x0 = std::min(static_cast<int>(x), nu_ - 1);
    x1 = x0 + 1 == nu_ ? 0 : x0 + 1;
    fx = static_cast<float>(x - x0);
  } else {
    x = std::clamp(x, 0.0, nu_ - 1.0);
    x0 = std::min(static_cast<int>(x), nu_ - 2);
    x1 = x0 + 1;
    fx = static_cast<float>(x - x0);
  }
  const int y0 = std::min(static_cast<int>(y), nv_ - 2);
  const float fy = static_cast<float>(y - y0);
  const Eigen::Array3f top = at(x0, y0) + fx * (at(x1, y0) - at(x0, y0));
  const Eigen::Array3f bottom = at(x0, y0 + 1) + fx * (at(x1, y0 + 1) - at(x0, y0 + 1));
  return top + fy * (bottom - top);
}

void Lightmap::FillInvalid(const std::vector<bool>& valid_in) {
  MGSO_CHECK(valid_in.size() == values_.size(), "lightmap mask size");
  std::vector<bool> valid = valid_in;
  if (std::none_of(valid.begin(), valid.end(), [](bool v) { return v; })) return;
  bool changed = true;
  while (changed) {
    changed = false;
    std::vector<bool> next = valid;
    for (int j = 0; j < nv_; ++j) {
      for (int i = 0; i < nu_; ++i) {
        if (valid[static_cast<std::size_t>(j) * nu_ + i]) continue;
        Eigen::Array3f sum = Eigen::Array3f::Zero();
        int count = 0;
        const int di[4] = {-1, 1, 0, 0};
        const int dj[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          int ni = i + di[k];
          const int nj = j + dj[k];
          if (wraps_u_) ni = (ni + nu_) % nu_;
          if (ni < 0 || nj < 0 || ni >= nu_ || nj >= nv_) continue;
          if (!valid[static_cast<std::size_t>(nj) * nu_ + ni]) continue;
          sum += at(ni, nj);
          ++count;
        }
        if (count > 0) {
          at(i, j) = sum / static_cast<float>(count);
          next[static_cast<std::size_t>(j) * nu_ + i] = true;
          changed = true;
        }
      }
    }
    valid = std::move(next);
  }
}

void Lightmap::Smooth() {
  std::vector<Eigen::Array3f> tmp(values_.size());
  auto index_u = [&](int i) {
    if (wraps_u_) return (i + nu_) % nu_;
    return std::clamp(i, 0, nu_ - 1);
  };
  for (int j = 0; j < nv_; ++j) {
    for (int i = 0; i < nu_; ++i) {
      tmp[static_cast<std::size_t>(j) * nu_ + i] =
          0.25f * at(index_u(i - 1), j) + 0.5f * at(i, j) + 0.25f * at(index_u(i + 1), j);
    }
  }
  for (int j = 0; j < nv_; ++j) {
    for (int i = 0; i < nu_; ++i) {
      const int j0 = std::max(0, j - 1);
      const int j1 = std::min(nv_ - 1, j + 1);
      at(i, j) = 0.25f * tmp[static_cast<std::size_t>(j0) * nu_ + i] +
                 0.5f * tmp[static_cast<std::size_t>(j) * nu_ + i] +
                 0.25f * tmp[static_cast<std::size_t>(j1) * nu_ + i];
    }
  }
}

void Lightmap::Scale(float factor) {
  for (Eigen::Array3f& v : values_) v *= factor;
}

void Lightmap::Write(ByteWriter& out) const {
  out.Value(nu_);
  out.Value(nv_);
  out.Value(wraps_u_);
  for (const double v : {size_.x(), size_.y(), step_.x(), step_.y()}) out.Value(v);
  std::vector<float> values;
  values.reserve(values_.size() * 3);
  for (const Eigen::Array3f& value : values_)
    values.insert(values.end(), {value[0], value[1], value[2]});
  out.Array(values.data(), values.size());
}

bool Lightmap::Read(ByteReader& in, Lightmap* map) {
  Lightmap m;
  double size_x = 0.0;
  double size_y = 0.0;
  double step_x = 0.0;
  double step_y = 0.0;
  std::vector<float> values;
  if (!in.Value(&m.nu_) || !in.Value(&m.nv_) || !in.Value(&m.wraps_u_) || !in.Value(&size_x) ||
      !in.Value(&size_y) || !in.Value(&step_x) || !in.Value(&step_y) || !in.Array(&values)) {
    return false;
  }
  const std::size_t nodes =
      static_cast<std::size_t>(std::max(m.nu_, 0)) * static_cast<std::size_t>(std::max(m.nv_, 0));
  if (m.nu_ < 0 || m.nv_ < 0 || values.size() != nodes * 3) return false;
  m.size_ = Vec2d(size_x, size_y);
  m.step_ = Vec2d(step_x, step_y);
  m.values_.resize(nodes);
  for (std::size_t k = 0; k < nodes; ++k) {
    m.values_[k] = Eigen::Array3f(values[3 * k], values[3 * k + 1], values[3 * k + 2]);
  }
  *map = std::move(m);
  return true;
}

}  // namespace mgso::synth
