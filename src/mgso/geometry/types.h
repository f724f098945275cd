#pragma once
// Fixed-size Eigen vocabulary shared by every module: `Vec3<T>` for templated code, `Vec3d` /
// `Vec3f` for concrete code.

#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mgso {

inline constexpr double kPi = std::numbers::pi;

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Vec6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Vec7 = Eigen::Matrix<T, 7, 1>;
template <typename T>
using VecX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

template <typename T>
using Mat2 = Eigen::Matrix<T, 2, 2>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Mat4 = Eigen::Matrix<T, 4, 4>;
template <typename T>
using Mat6 = Eigen::Matrix<T, 6, 6>;
template <typename T>
using Mat7 = Eigen::Matrix<T, 7, 7>;
template <typename T>
using Mat23 = Eigen::Matrix<T, 2, 3>;
template <typename T>
using Mat34 = Eigen::Matrix<T, 3, 4>;
template <typename T>
using Mat36 = Eigen::Matrix<T, 3, 6>;
template <typename T>
using Mat37 = Eigen::Matrix<T, 3, 7>;
template <typename T>
using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

template <typename T>
using Quat = Eigen::Quaternion<T>;

using Vec2d = Vec2<double>;
using Vec3d = Vec3<double>;
using Vec4d = Vec4<double>;
using Vec6d = Vec6<double>;
using Vec7d = Vec7<double>;
using VecXd = VecX<double>;
using Mat2d = Mat2<double>;
using Mat3d = Mat3<double>;
using Mat4d = Mat4<double>;
using Mat6d = Mat6<double>;
using Mat7d = Mat7<double>;
using Mat23d = Mat23<double>;
using Mat34d = Mat34<double>;
using Mat36d = Mat36<double>;
using MatXd = MatX<double>;
using Quatd = Quat<double>;

using Vec2f = Vec2<float>;
using Vec3f = Vec3<float>;
using Vec4f = Vec4<float>;
using Vec6f = Vec6<float>;
using Vec7f = Vec7<float>;
using VecXf = VecX<float>;
using Mat2f = Mat2<float>;
using Mat3f = Mat3<float>;
using Mat4f = Mat4<float>;
using Mat6f = Mat6<float>;
using Mat23f = Mat23<float>;
using Mat34f = Mat34<float>;
using Mat36f = Mat36<float>;
using MatXf = MatX<float>;
using Quatf = Quat<float>;

}  // namespace mgso
