// Franka's published modified DH parameters of the Panda, written out here rather than read from
// the scene configuration, so the tests that compare against them also catch a wrong
// configuration, a wrong URDF writer or a wrong MJCF builder.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ortamp::testing_support {

inline constexpr double kA[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
inline constexpr double kD[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
inline constexpr double kAlpha[7] = {0,         -M_PI / 2, M_PI / 2, M_PI / 2,
                                     -M_PI / 2, M_PI / 2,  M_PI / 2};
inline constexpr double kFlangeD = 0.107;

// T_{i-1,i} = Rx(alpha) Tx(a) Rz(q) Tz(d), Craig's convention.
inline Eigen::Isometry3d dhStep(double a, double d, double alpha, double q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  t.translate(Eigen::Vector3d(a, 0, 0));
  t.rotate(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0, 0, d));
  return t;
}

inline double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace ortamp::testing_support
