// Forward kinematics of the Panda arm on the mobile base, from the robot's kinematic chain
// (sim/model/robot_chain.h: parsed from the URDF, or made from the modified DH parameters).
//
// Frames: the base slides along its rail (joint base_x; world x for the project's robot) and
// carries panda_link0 (the arm mount); baseMotion() is the one place where a base pose becomes a
// transform, everything else (mountInWorld, the chain, the IK's reach bound, the grasp seed table)
// derives from it; link i (1..7) follows from link i-1 by the joint's fixed origin (R_i, t_i)
// and Rz(q_i); the flange (panda_link8), the hand (panda_hand: Franka's convention, fingers open
// along hand y, hand z is the approach) and the TCP (panda_hand_tcp) follow link 7 by fixed
// joints. With the project's URDF, R_i = Rx(alpha_i) and t_i = (a_i, -d_i sin alpha_i,
// d_i cos alpha_i): Craig's Rx(alpha) Tx(a) Rz(q) Tz(d).
//
// Thread safety: an ArmKinematics is immutable after construction; every method is const, touches
// no shared state and allocates nothing, so any number of threads may call it concurrently.
//
// This header deliberately includes only Eigen. The templated chain (tcpFrameT, linkFrameT) works
// with any scalar that supports +, -, *, * double and ADL cos/sin (double, ceres::Jet), so an IK
// cost can autodiff it without this header depending on Ceres. The constant origins are applied
// as precomputed column recipes: a zero entry costs nothing and a +-1 a copy, so the Panda's
// 90-degree twists cost no multiplications, and the values equal those of the closed-form DH chain
// bit for bit (entries snapped as in sim/model/robot_chain.h).
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/model/robot_chain.h"
#include "sim/model/robot_config.h"
#include "sim/model/scene_config.h"

namespace ortamp {

class ArmKinematics {
 public:
  static constexpr int kNumJoints = 7;
  using Joints = std::array<double, kNumJoints>;

  // From a chain that passed the URDF parser's checks (parseRobotUrdf, robotChainFromDh).
  explicit ArmKinematics(const RobotChain& chain);
  // The chain of robotChainFromDh(arm, gripper, {}): the one the generated URDF parses to.
  ArmKinematics(const ArmConfig& arm, const GripperConfig& gripper);

  // The rigid motion that carries everything on the base from the base at the rail's zero to
  // `base`: today a translation by base.x_m along the rail axis (the identity rotation). The one
  // place where a base pose becomes a transform; a base that also moves in y or turns in yaw
  // changes this function (and BasePose), and the rest follows.
  Eigen::Isometry3d baseMotion(const BasePose& base) const;
  // World pose of panda_link0 (the arm mount) with the base at `base`: baseMotion(base) applied to
  // the mount's pose with the base at the rail's zero.
  Eigen::Isometry3d mountInWorld(const BasePose& base) const;

  // World pose of link frame i: 0 = panda_link0, 1..7 = panda_link1..panda_link7.
  // i outside [0, 7] is clamped.
  Eigen::Isometry3d linkPose(const RobotConfig& c, int i) const;
  // World pose of the flange (panda_link8).
  Eigen::Isometry3d flangePose(const RobotConfig& c) const;
  // World pose of the hand (panda_hand).
  Eigen::Isometry3d handPose(const RobotConfig& c) const;
  // World pose of the tool centre point (panda_hand_tcp).
  Eigen::Isometry3d tcpPose(const RobotConfig& c) const;
  // The same with the base as a bare slide: kept only for bench/cli/cmd_play.cc, which this
  // change leaves alone; new code passes a RobotConfig.
  Eigen::Isometry3d tcpPose(double base_x_m, const Joints& q) const {
    return tcpPose(RobotConfig{base_x_m, q});
  }

  // True when every joint lies in [q_min, q_max] (inclusive).
  bool withinLimits(const Joints& q) const;

  const Joints& qMin() const { return q_min_; }
  const Joints& qMax() const { return q_max_; }

  // The generic chain: world position p and rotation R of link frame i (0..7) for the base at
  // `base` and joint values q[0..6] of scalar type T (only q[0..i-1] are read).
  template <typename T>
  void linkFrameT(const BasePose& base, const T* q, int i, Eigen::Matrix<T, 3, 1>& p,
                  Eigen::Matrix<T, 3, 3>& R) const {
    const Eigen::Isometry3d mount = mountInWorld(base);
    for (int k = 0; k < 3; ++k) {
      p[k] = T(mount.translation()[k]);
      for (int m = 0; m < 3; ++m) R(k, m) = T(mount.linear()(k, m));
    }
    Eigen::Matrix<T, 3, 3> A;
    for (int j = 0; j < i; ++j) {
      using std::cos;
      using std::sin;
      const T cq = cos(q[j]);
      const T sq = sin(q[j]);
      // The origin (R_j, t_j) in the parent frame, then Rz(q) expanded by columns: the origin
      // part is constant, so the trigonometry of q is all that multiplies two T's.
      addOffset(joint_steps_[j].offset, R, p);
      rotate(joint_steps_[j].rotation, R, A);
      for (int k = 0; k < 3; ++k) {
        R(k, 0) = cq * A(k, 0) + sq * A(k, 1);
        R(k, 1) = cq * A(k, 1) - sq * A(k, 0);
        R(k, 2) = A(k, 2);
      }
    }
  }

  // World position and rotation (columns = hand x, y, z) of the TCP for the base at `base` and
  // joint values q[0..6].
  template <typename T>
  void tcpFrameT(const BasePose& base, const T* q, Eigen::Matrix<T, 3, 1>& p,
                 Eigen::Matrix<T, 3, 3>& R) const {
    linkFrameT(base, q, kNumJoints, p, R);
    applyStep(tcp_step_, p, R);
  }

 private:
  // One column of A = R M for a constant rotation M: the n nonzero entries of M's column, in
  // row order. When they are all of one magnitude (`uniform`), coef holds their signs and the
  // column is scale * (+-R.col(row[0]) +- ...), the form a hand-written chain uses.
  struct Column {
    int n = 0;
    std::array<int, 3> row{};
    std::array<double, 3> coef{};
    bool uniform = false;
    double scale = 1.0;
  };
  struct Rotation {
    std::array<Column, 3> col;
  };
  // R t for a constant t: its n nonzero components.
  struct Offset {
    int n = 0;
    std::array<int, 3> axis{};
    std::array<double, 3> value{};
  };
  // A fixed transform (M, t) applied to a frame (p, R): p += R t, R = R M.
  struct Step {
    Offset offset;
    Rotation rotation;
  };
  static Step makeStep(const Eigen::Matrix3d& M, const Eigen::Vector3d& t);

  template <typename T>
  static void addOffset(const Offset& o, const Eigen::Matrix<T, 3, 3>& R,
                        Eigen::Matrix<T, 3, 1>& p) {
    if (o.n == 0) return;
    for (int k = 0; k < 3; ++k) {
      T s = o.value[0] * R(k, o.axis[0]);
      for (int m = 1; m < o.n; ++m) s += o.value[m] * R(k, o.axis[m]);
      p[k] += s;
    }
  }

  template <typename T>
  static void rotate(const Rotation& M, const Eigen::Matrix<T, 3, 3>& R,
                     Eigen::Matrix<T, 3, 3>& A) {
    for (int c = 0; c < 3; ++c) {
      const Column& col = M.col[c];
      if (col.uniform) {
        for (int k = 0; k < 3; ++k) {
          T s = col.coef[0] > 0 ? R(k, col.row[0]) : T(-R(k, col.row[0]));
          for (int m = 1; m < col.n; ++m) {
            if (col.coef[m] > 0)
              s += R(k, col.row[m]);
            else
              s -= R(k, col.row[m]);
          }
          if (col.scale != 1.0) s *= col.scale;
          A(k, c) = s;
        }
      } else {
        for (int k = 0; k < 3; ++k) {
          T s = col.coef[0] * R(k, col.row[0]);
          for (int m = 1; m < col.n; ++m) s += col.coef[m] * R(k, col.row[m]);
          A(k, c) = s;
        }
      }
    }
  }

  template <typename T>
  static void applyStep(const Step& step, Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 3, 3>& R) {
    addOffset(step.offset, R, p);
    Eigen::Matrix<T, 3, 3> A;
    rotate(step.rotation, R, A);
    R = A;
  }

  // panda_link0 with the base at the rail's zero (rotation, position), and the rail's axis.
  Eigen::Matrix3d link0_rotation_ = Eigen::Matrix3d::Identity();
  std::array<double, 3> link0_offset_{};
  std::array<double, 3> base_axis_{};
  std::array<Step, kNumJoints> joint_steps_{};  // origins of panda_joint1..7
  Step flange_step_;                            // link 7 -> flange
  Step tcp_step_;                               // link 7 -> TCP
  Step tcp_to_hand_step_;                       // TCP -> hand (the inverse of hand -> TCP)
  Joints q_min_{};
  Joints q_max_{};
};

}  // namespace ortamp
