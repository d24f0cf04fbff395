// Forward kinematics of the Panda arm on the mobile base (modified DH, Craig's convention).
//
// Frames: the mobile base frame sits at world (base_x, 0, 0) with axes aligned to the world;
// panda_link0 is translated by ArmConfig::mount_in_base_m from it. Link i (1..7) follows from
// link i-1 by Rx(alpha_i) Tx(a_i) Rz(q_i) Tz(d_i); the flange is link7 * Tz(flange_d); the hand is
// flange * Rz(-pi/4) (Franka's convention: fingers open along hand y, hand z is the approach);
// the TCP is hand * Tz(flange_to_tcp_m).
//
// Thread safety: an ArmKinematics is immutable after construction; every method is const, touches
// no shared state and allocates nothing, so any number of threads may call it concurrently.
//
// This header deliberately includes only Eigen. The templated chain (tcpFrameT, linkFrameT) works
// with any scalar that supports +, -, * and ADL cos/sin (double, ceres::Jet), so an IK cost can
// autodiff it without this header depending on Ceres.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene_config.h"

namespace ortamp {

class ArmKinematics {
 public:
  static constexpr int kNumJoints = 7;
  using Joints = std::array<double, kNumJoints>;

  ArmKinematics(const ArmConfig& arm, const GripperConfig& gripper);

  // World pose of link frame i: 0 = panda_link0, 1..7 = panda_link1..panda_link7.
  // i outside [0, 7] is clamped.
  Eigen::Isometry3d linkPose(double base_x_m, const Joints& q, int i) const;
  // World pose of the flange (link7 * Tz(flange_d)).
  Eigen::Isometry3d flangePose(double base_x_m, const Joints& q) const;
  // World pose of the hand (flange * Rz(-pi/4)).
  Eigen::Isometry3d handPose(double base_x_m, const Joints& q) const;
  // World pose of the tool centre point (hand * Tz(flange_to_tcp)); its axes are the hand's.
  Eigen::Isometry3d tcpPose(double base_x_m, const Joints& q) const;

  // True when every joint lies in [q_min, q_max] (inclusive).
  bool withinLimits(const Joints& q) const;

  const Joints& qMin() const { return q_min_; }
  const Joints& qMax() const { return q_max_; }

  // The generic chain: world position p and rotation R of link frame i (0..7) for joint values
  // q[0..6] of scalar type T (only q[0..i-1] are read).
  template <typename T>
  void linkFrameT(double base_x_m, const T* q, int i, Eigen::Matrix<T, 3, 1>& p,
                  Eigen::Matrix<T, 3, 3>& R) const {
    p = Eigen::Matrix<T, 3, 1>(T(base_x_m + mount_[0]), T(mount_[1]), T(mount_[2]));
    R.setIdentity();
    for (int j = 0; j < i; ++j) {
      using std::cos;
      using std::sin;
      const T cq = cos(q[j]);
      const T sq = sin(q[j]);
      // R_j = R_{j-1} Rx(alpha) Rz(q), expanded by columns: the alpha part is constant, so the
      // trigonometry of q is all that depends on T.
      const Eigen::Matrix<T, 3, 1> c0 = R.col(0);
      const Eigen::Matrix<T, 3, 1> u = T(ca_[j]) * R.col(1) + T(sa_[j]) * R.col(2);
      const Eigen::Matrix<T, 3, 1> z = T(ca_[j]) * R.col(2) - T(sa_[j]) * R.col(1);
      // The offset Rx(alpha) (a, 0, 0) + Rx(alpha) Rz(q) (0, 0, d) = a x_{j-1} + d z_j.
      p += T(a_[j]) * c0 + T(d_[j]) * z;
      R.col(0) = cq * c0 + sq * u;
      R.col(1) = cq * u - sq * c0;
      R.col(2) = z;
    }
  }

  // World position and rotation (columns = hand x, y, z) of the TCP for joint values q[0..6].
  template <typename T>
  void tcpFrameT(double base_x_m, const T* q, Eigen::Matrix<T, 3, 1>& p,
                 Eigen::Matrix<T, 3, 3>& R) const {
    linkFrameT(base_x_m, q, kNumJoints, p, R);
    p += T(flange_d_ + tcp_offset_) * R.col(2);
    // Rz(-pi/4): x_h = (x7 - y7) / sqrt 2, y_h = (x7 + y7) / sqrt 2.
    const T h(0.70710678118654752440);
    const Eigen::Matrix<T, 3, 1> x7 = R.col(0);
    const Eigen::Matrix<T, 3, 1> y7 = R.col(1);
    R.col(0) = h * (x7 - y7);
    R.col(1) = h * (x7 + y7);
  }

 private:
  std::array<double, kNumJoints> a_{};
  std::array<double, kNumJoints> d_{};
  std::array<double, kNumJoints> ca_{};  // cos(alpha), snapped to exact 0 / +-1 where it is one
  std::array<double, kNumJoints> sa_{};  // sin(alpha), likewise
  double flange_d_ = 0.0;
  double tcp_offset_ = 0.0;
  std::array<double, 3> mount_{};
  Joints q_min_{};
  Joints q_max_{};
};

}  // namespace ortamp
