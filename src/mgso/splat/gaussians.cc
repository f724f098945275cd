#include "mgso/splat/gaussians.h"

#include <algorithm>
#include <cstddef>

#include "mgso/util/error.h"

namespace mgso::splat {

int Gaussians::Dims(Param p) const {
  switch (p) {
    case Param::kPosition:
    case Param::kLogScale:
    case Param::kColor:
      return 3;
    case Param::kRotation:
      return 4;
    case Param::kOpacity:
      return 1;
    case Param::kShRest:
      return 3 * ShRestCoefficients(sh_degree);
  }
  return 0;
}

std::vector<float>& Gaussians::Data(Param p) {
  return const_cast<std::vector<float>&>(static_cast<const Gaussians&>(*this).Data(p));
}

const std::vector<float>& Gaussians::Data(Param p) const {
  switch (p) {
    case Param::kPosition:
      return position;
    case Param::kLogScale:
      return log_scale;
    case Param::kRotation:
      return rotation;
    case Param::kOpacity:
      return opacity_logit;
    case Param::kColor:
      return color;
    case Param::kShRest:
      return sh_rest;
  }
  return position;
}

Gaussians Gaussians::Zeros(int n, int sh_degree) {
  MGSO_CHECK(n >= 0 && sh_degree >= 0 && sh_degree <= 3,
             "bad Gaussians shape " << n << ", degree " << sh_degree);
  Gaussians g;
  g.sh_degree = sh_degree;
  for (int p = 0; p < kNumParams; ++p) {
    g.Data(static_cast<Param>(p))
        .assign(static_cast<std::size_t>(n) * g.Dims(static_cast<Param>(p)), 0.0f);
  }
  return g;
}

void Gaussians::SetZero() {
  for (int p = 0; p < kNumParams; ++p) {
    std::vector<float>& data = Data(static_cast<Param>(p));
    std::fill(data.begin(), data.end(), 0.0f);
  }
}

void Gaussians::AppendRow(const Gaussians& source, int i) {
  MGSO_CHECK(&source != this, "appending a row of the store to itself (copy it first)");
  MGSO_CHECK(source.sh_degree == sh_degree, "appending a row of another SH degree");
  MGSO_CHECK(i >= 0 && i < source.size(), "row " << i << " out of range");
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const int d = Dims(param);
    const std::vector<float>& from = source.Data(param);
    std::vector<float>& to = Data(param);
    to.insert(to.end(), from.begin() + static_cast<std::ptrdiff_t>(i) * d,
              from.begin() + static_cast<std::ptrdiff_t>(i + 1) * d);
  }
}

void Gaussians::AppendZeros(int n) {
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    std::vector<float>& to = Data(param);
    to.resize(to.size() + static_cast<std::size_t>(n) * Dims(param), 0.0f);
  }
}

void Gaussians::Compact(std::span<const std::uint8_t> keep) {
  MGSO_CHECK(static_cast<int>(keep.size()) == size(),
             "keep mask of " << keep.size() << " rows for " << size());
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const std::size_t d = static_cast<std::size_t>(Dims(param));
    std::vector<float>& data = Data(param);
    std::size_t out = 0;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      if (!keep[i]) continue;
      if (out != i)
        std::copy_n(data.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                    data.begin() + static_cast<std::ptrdiff_t>(out * d));
      ++out;
    }
    data.resize(out * d);
  }
}

void Gaussians::Reserve(int n) {
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    Data(param).reserve(static_cast<std::size_t>(n) * Dims(param));
  }
}

void MoveRows(const SE3d& motion, std::span<const std::int32_t> rows, Gaussians* gaussians) {
  MGSO_CHECK(gaussians != nullptr, "no Gaussians");
  const Mat3d r = motion.rotation().matrix();
  const Vec3d t = motion.translation();
  const Eigen::Quaterniond q_r = motion.rotation().unit_quaternion();
  for (const std::int32_t row : rows) {
    MGSO_CHECK(row >= 0 && row < gaussians->size(), "row " << row << " out of range");
    float* p = gaussians->position.data() + 3 * static_cast<std::ptrdiff_t>(row);
    const Vec3d moved = r * Vec3d(p[0], p[1], p[2]) + t;
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(moved[k]);
    float* q = gaussians->rotation.data() + 4 * static_cast<std::ptrdiff_t>(row);  // w, x, y, z
    const Eigen::Quaterniond turned = q_r * Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    q[0] = static_cast<float>(turned.w());
    q[1] = static_cast<float>(turned.x());
    q[2] = static_cast<float>(turned.y());
    q[3] = static_cast<float>(turned.z());
  }
}

}  // namespace mgso::splat
