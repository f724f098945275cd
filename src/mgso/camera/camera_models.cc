#include "mgso/camera/camera_models.h"

#include <algorithm>
#include <cctype>

namespace mgso {
namespace {

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

template <typename Model>
std::optional<CameraModel> MakeModel(std::span<const double> params) {
  if (static_cast<int>(params.size()) != Model::kNumParams) return std::nullopt;
  typename Model::ParamsVector vector;
  for (int i = 0; i < Model::kNumParams; ++i) vector[i] = params[i];
  return Model(vector);
}

}  // namespace

std::optional<CameraModel> MakeCameraModel(std::string_view name, std::span<const double> params) {
  if (EqualsIgnoreCase(name, PinholeModel<double>::kName)) {
    return MakeModel<PinholeModel<double>>(params);
  }
  if (EqualsIgnoreCase(name, RadTanModel<double>::kName)) {
    if (params.size() == RadTanModel<double>::kNumParams - 1) {
      // DSO's 8-number form: k3 = 0.
      std::vector<double> with_k3(params.begin(), params.end());
      with_k3.push_back(0.0);
      return MakeModel<RadTanModel<double>>(with_k3);
    }
    return MakeModel<RadTanModel<double>>(params);
  }
  if (EqualsIgnoreCase(name, EquidistantModel<double>::kName) ||
      EqualsIgnoreCase(name, "KannalaBrandt")) {
    return MakeModel<EquidistantModel<double>>(params);
  }
  if (EqualsIgnoreCase(name, FovModel<double>::kName)) {
    return MakeModel<FovModel<double>>(params);
  }
  return std::nullopt;
}

bool Project(const Camera& camera, const Eigen::Vector3d& p_cam, Eigen::Vector2d* pixel) {
  return std::visit([&](const auto& model) { return model.Project(p_cam, pixel); }, camera.model);
}

bool Unproject(const Camera& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray) {
  return std::visit([&](const auto& model) { return model.Unproject(pixel, ray); }, camera.model);
}

bool InImage(const Camera& camera, const Eigen::Vector2d& pixel) {
  return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() <= camera.width - 1.0 &&
         pixel.y() <= camera.height - 1.0;
}

std::string ModelName(const Camera& camera) {
  return std::visit([](const auto& model) { return std::string(model.kName); }, camera.model);
}

std::vector<double> Params(const Camera& camera) {
  return std::visit(
      [](const auto& model) {
        const auto& params = model.params();
        return std::vector<double>(params.data(), params.data() + params.size());
      },
      camera.model);
}

Eigen::Vector4d Intrinsics(const Camera& camera) {
  return std::visit([](const auto& model) { return Eigen::Vector4d(model.params().head(4)); },
                    camera.model);
}

bool IsPinhole(const Camera& camera) {
  return std::holds_alternative<PinholeModel<double>>(camera.model);
}

}  // namespace mgso
