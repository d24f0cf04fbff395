#include "sim/motion/ik.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include "sim/common/random.h"

namespace ortamp {
namespace {

using Joints = std::array<double, 7>;
constexpr int kN = ArmKinematics::kNumJoints;

// Orientation residuals are unit-vector differences (~ radians for small errors); 0.1 m per rad
// makes the 0.01 rad tolerance cost as much as the 1 mm one, so neither dominates the LM steps.
constexpr double kOrientationWeight = 0.1;

// The residuals of a horizontal side grasp: TCP position (3), hand z - approach (3), hand y . world
// z (1). Seven residuals for seven joints: the arm keeps one redundant degree of freedom.
struct GraspResidual {
  const ArmKinematics* kin;
  BasePose base;
  Eigen::Vector3d p;  // target TCP position
  Eigen::Vector3d a;  // approach direction

  template <typename T>
  bool operator()(const T* q, T* r) const {
    Eigen::Matrix<T, 3, 1> pt;
    Eigen::Matrix<T, 3, 3> R;
    kin->tcpFrameT(base, q, pt, R);
    const T w(kOrientationWeight);
    for (int k = 0; k < 3; ++k) {
      r[k] = pt[k] - T(p[k]);
      r[3 + k] = w * (R(k, 2) - T(a[k]));
    }
    r[6] = w * R(2, 1);
    return true;
  }
};

// The residuals of a full pose: position (3) and the three axis differences (9). The sum of the
// squared axis differences is 4 (1 - cos angle), so it has no spurious minima away from angle 0.
struct PoseResidual {
  const ArmKinematics* kin;
  BasePose base;
  Eigen::Vector3d p;
  Eigen::Matrix3d Rt;

  template <typename T>
  bool operator()(const T* q, T* r) const {
    Eigen::Matrix<T, 3, 1> pt;
    Eigen::Matrix<T, 3, 3> R;
    kin->tcpFrameT(base, q, pt, R);
    const T w(kOrientationWeight);
    for (int k = 0; k < 3; ++k) {
      r[k] = pt[k] - T(p[k]);
      for (int c = 0; c < 3; ++c) r[3 + 3 * c + k] = w * (R(k, c) - T(Rt(k, c)));
    }
    return true;
  }
};

struct Errors {
  double position_m;
  double angle_rad;
};

Errors graspErrors(const GraspResidual& f, const Joints& q) {
  Eigen::Vector3d pt;
  Eigen::Matrix3d R;
  f.kin->tcpFrameT(f.base, q.data(), pt, R);
  const Eigen::Vector3d z = R.col(2);
  const double approach = std::atan2(z.cross(f.a).norm(), z.dot(f.a));
  const double roll = std::abs(std::asin(std::clamp(R(2, 1), -1.0, 1.0)));
  return {(pt - f.p).norm(), std::max(approach, roll)};
}

Errors poseErrors(const PoseResidual& f, const Joints& q) {
  Eigen::Vector3d pt;
  Eigen::Matrix3d R;
  f.kin->tcpFrameT(f.base, q.data(), pt, R);
  const Eigen::AngleAxisd err(f.Rt.transpose() * R);
  return {(pt - f.p).norm(), std::abs(err.angle())};
}

// Stops LM as soon as the residual is well inside the tolerances: Ceres' own convergence tests
// would spend further iterations polishing digits that nobody needs.
class StopWhenGoodEnough final : public ceres::IterationCallback {
 public:
  explicit StopWhenGoodEnough(double cost) : cost_(cost) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    return s.cost <= cost_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double cost_;
};

uint64_t mix(uint64_t h, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return splitmix64(h ^ bits);
}

// The base pose into the restart generator's seed.
uint64_t mix(uint64_t h, const BasePose& base) { return mix(h, base.x_m); }

template <typename Functor, int kResiduals, typename ErrorFn>
IkResult runIk(const ArmKinematics& kin, const IkOptions& opt, Functor functor, uint64_t seed,
               const Joints& q_seed, ErrorFn errors) {
  const Joints& lo = kin.qMin();
  const Joints& hi = kin.qMax();

  Joints q;
  for (int i = 0; i < kN; ++i) q[i] = std::clamp(q_seed[i], lo[i], hi[i]);

  // The bounded problem, built only when a start needs it (most solves end in TinySolver, and
  // building a ceres::Problem costs about a hundred allocations). One problem for all starts:
  // only the parameter values change between them, so it is built at most once per call, without
  // transferring ownership.
  ceres::AutoDiffCostFunction<Functor, kResiduals, kN> cost(&functor, ceres::DO_NOT_TAKE_OWNERSHIP);
  std::optional<ceres::Problem> problem;
  const auto boundedProblem = [&]() -> ceres::Problem& {
    if (!problem) {
      ceres::Problem::Options popts;
      popts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      popts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      popts.enable_fast_removal = false;
      problem.emplace(popts);
      problem->AddResidualBlock(&cost, nullptr, q.data());
      for (int i = 0; i < kN; ++i) {
        problem->SetParameterLowerBound(q.data(), i, lo[i]);
        problem->SetParameterUpperBound(q.data(), i, hi[i]);
      }
    }
    return *problem;
  };

  // Early exit at a residual norm of 1/20 of the tighter tolerance: far enough inside that the
  // unweighted errors pass, near enough that a warm start takes two or three iterations.
  const double r_stop =
      0.05 * std::min(opt.position_tolerance_m, kOrientationWeight * opt.angle_tolerance_rad);
  StopWhenGoodEnough stop(0.5 * r_stop * r_stop);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  so.max_num_iterations = opt.max_iterations;
  // A start that stalls in a local minimum should give up fast and leave time to the restarts.
  so.function_tolerance = 1e-8;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.callbacks.push_back(&stop);
  // With bounds, Ceres follows each LM step with a projected Armijo line search that costs more
  // Jacobian evaluations than the step itself; the bounds still hold without it (the step is
  // projected onto them), and warm solves are faster at about the same success
  // (docs/experiments.md).
  so.max_num_line_search_step_size_iterations = 0;

  std::mt19937_64 rng(seed);
  IkResult best;
  best.q_rad = q;
  best.position_error_m = std::numeric_limits<double>::infinity();
  best.angle_error_rad = std::numeric_limits<double>::infinity();
  double best_score = std::numeric_limits<double>::infinity();

  // Every start runs Ceres' TinySolver first: the same Levenberg-Marquardt on a fixed-size
  // problem, without the general solver's setup (about 145 allocations and a timer per Solve),
  // several times cheaper. It has no bounds, so a start that converges outside the joint limits
  // is solved again from the same start by the bounded solver.
  ceres::TinySolverAutoDiffFunction<Functor, kResiduals, kN> tiny_f(functor);
  ceres::TinySolver<ceres::TinySolverAutoDiffFunction<Functor, kResiduals, kN>> tiny;
  tiny.options.max_num_iterations = opt.max_iterations;
  tiny.options.cost_threshold = 0.5 * r_stop * r_stop;
  tiny.options.function_tolerance = 1e-8;
  tiny.options.gradient_tolerance = 1e-12;
  tiny.options.parameter_tolerance = 1e-10;

  const auto consider = [&](const Joints& qc, int attempt) {
    const Errors e = errors(functor, qc);
    const bool ok = e.position_m <= opt.position_tolerance_m &&
                    e.angle_rad <= opt.angle_tolerance_rad && kin.withinLimits(qc);
    const double score =
        e.position_m / opt.position_tolerance_m + e.angle_rad / opt.angle_tolerance_rad;
    if (ok || (kin.withinLimits(qc) && score < best_score)) {
      best_score = score;
      best.success = ok;
      best.q_rad = qc;
      best.position_error_m = e.position_m;
      best.angle_error_rad = e.angle_rad;
      best.restarts_used = attempt;
    }
    return ok;
  };

  for (int attempt = 0; attempt <= opt.max_restarts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kN; ++i) {
        const double u = unitInterval(rng);
        q[i] = lo[i] + u * (hi[i] - lo[i]);
      }
    }
    const Joints start = q;
    Eigen::Matrix<double, kN, 1> x = Eigen::Map<const Eigen::Matrix<double, kN, 1>>(q.data());
    tiny.Solve(tiny_f, &x);
    Joints qt;
    for (int i = 0; i < kN; ++i) qt[i] = x[i];
    if (kin.withinLimits(qt)) {
      if (consider(qt, attempt)) break;
      // A random start that misses inside the limits goes to the next start; the warm start is
      // worth the bounded solver too (it often converges where the unbounded steps stalled).
      if (attempt > 0) continue;
    }
    // Outside the limits, or the warm start: the bounded solver from the same start.
    q = start;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &boundedProblem(), &summary);
    if (consider(q, attempt)) break;
  }
  return best;
}

}  // namespace

PandaIk::PandaIk(const ArmConfig& arm, const GripperConfig& gripper, IkOptions options)
    : kin_(arm, gripper), options_(options) {
  computeReachBound();
}

PandaIk::PandaIk(const RobotChain& chain, IkOptions options) : kin_(chain), options_(options) {
  computeReachBound();
}

// The bound, from the chain's structure: joints 1 and 2 turn about axes through the shoulder S,
// joint 3 about the upper arm's axis through S, so |S - W| (W = panda_link6's origin, the wrist)
// depends on q4 alone; W to the flange F is rigid in link 6 (q7 turns about an axis through F).
// Hence |S - F| <= max over q4 of |S - W| + |W - F|. Each claim is checked numerically at random
// configurations before the bound is used; the maximum over q4 is taken on a fine grid plus its
// Lipschitz slack.
void PandaIk::computeReachBound() {
  shoulder_to_flange_max_m_ = 0;
  const Joints zero{};
  // At the rail's zero: the shoulder of a base elsewhere is baseMotion(base) * s0.
  const auto at = [](const Joints& q) { return RobotConfig::at(BasePose{}, q); };
  const Eigen::Vector3d s0 = kin_.linkPose(at(zero), 2).translation();
  const auto wristGap = [&](const Joints& q) {
    return (kin_.linkPose(at(q), 6).translation() - kin_.flangePose(at(q)).translation()).norm();
  };
  const auto shoulderToWrist = [&](const Joints& q) {
    return (kin_.linkPose(at(q), 6).translation() - s0).norm();
  };
  const double wf = wristGap(zero);
  std::mt19937_64 rng(12345);
  const Joints& lo = kin_.qMin();
  const Joints& hi = kin_.qMax();
  for (int trial = 0; trial < 200; ++trial) {
    Joints q;
    for (int i = 0; i < kN; ++i) q[i] = lo[i] + unitInterval(rng) * (hi[i] - lo[i]);
    Joints only4 = zero;
    only4[3] = q[3];
    if ((kin_.linkPose(at(q), 2).translation() - s0).norm() > 1e-9 ||
        std::abs(wristGap(q) - wf) > 1e-9 ||
        std::abs(shoulderToWrist(q) - shoulderToWrist(only4)) > 1e-9)
      return;  // not the structure the bound relies on
  }
  const int steps = 20000;
  const double dq = (hi[3] - lo[3]) / steps;
  double best = 0, lipschitz = 0;
  for (int k = 0; k <= steps; ++k) {
    Joints q = zero;
    q[3] = lo[3] + k * dq;
    best = std::max(best, shoulderToWrist(q));
    // |d|S-W|/dq4| <= the distance of W from joint 4's axis point.
    lipschitz = std::max(
        lipschitz,
        (kin_.linkPose(at(q), 6).translation() - kin_.linkPose(at(q), 4).translation()).norm());
  }
  shoulder_at_zero_base_ = s0;
  flange_from_tcp_m_ =
      (kin_.tcpPose(at(zero)).translation() - kin_.flangePose(at(zero)).translation()).norm();
  shoulder_to_flange_max_m_ = best + 0.5 * dq * lipschitz + wf;
}

IkResult PandaIk::solve(const GraspPose& target, const BasePose& base, const ArmQ& q_seed) const {
  GraspResidual f{&kin_, base, target.tcp_world_m,
                  Eigen::Vector3d(std::cos(target.yaw_rad), std::sin(target.yaw_rad), 0.0)};
  if (shoulder_to_flange_max_m_ > 0) {
    // The flange of a side grasp sits behind the TCP along the approach: out of reach, no IK.
    const Eigen::Vector3d flange = f.p - flange_from_tcp_m_ * f.a;
    const Eigen::Vector3d shoulder = kin_.baseMotion(base) * shoulder_at_zero_base_;
    const double excess = (flange - shoulder).norm() - shoulder_to_flange_max_m_;
    if (excess > options_.position_tolerance_m) {
      IkResult out;
      out.q_rad = q_seed;
      for (int i = 0; i < kN; ++i)
        out.q_rad[i] = std::clamp(q_seed[i], kin_.qMin()[i], kin_.qMax()[i]);
      out.position_error_m = excess;
      out.angle_error_rad = 0;
      out.restarts_used = 0;
      return out;
    }
  }
  uint64_t h = splitmix64(options_.seed ^ 0x67726173ull);  // "gras"
  for (int k = 0; k < 3; ++k) h = mix(h, target.tcp_world_m[k]);
  h = mix(mix(h, target.yaw_rad), base);
  return runIk<GraspResidual, 7>(kin_, options_, f, h, q_seed, graspErrors);
}

IkResult PandaIk::solvePose(const Eigen::Isometry3d& tcp_world, const BasePose& base,
                            const ArmQ& q_seed) const {
  PoseResidual f{&kin_, base, tcp_world.translation(), tcp_world.linear()};
  uint64_t h = splitmix64(options_.seed ^ 0x706f7365ull);  // "pose"
  for (int k = 0; k < 3; ++k) h = mix(h, tcp_world.translation()[k]);
  for (int k = 0; k < 9; ++k) h = mix(h, tcp_world.linear().data()[k]);
  h = mix(h, base);
  return runIk<PoseResidual, 12>(kin_, options_, f, h, q_seed, poseErrors);
}

}  // namespace ortamp
