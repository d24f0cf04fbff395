#include "sim/ik.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include "sim/random.h"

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
  double base_x;
  Eigen::Vector3d p;  // target TCP position
  Eigen::Vector3d a;  // approach direction

  template <typename T>
  bool operator()(const T* q, T* r) const {
    Eigen::Matrix<T, 3, 1> pt;
    Eigen::Matrix<T, 3, 3> R;
    kin->tcpFrameT(base_x, q, pt, R);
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
  double base_x;
  Eigen::Vector3d p;
  Eigen::Matrix3d Rt;

  template <typename T>
  bool operator()(const T* q, T* r) const {
    Eigen::Matrix<T, 3, 1> pt;
    Eigen::Matrix<T, 3, 3> R;
    kin->tcpFrameT(base_x, q, pt, R);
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
  f.kin->tcpFrameT(f.base_x, q.data(), pt, R);
  const Eigen::Vector3d z = R.col(2);
  const double approach = std::atan2(z.cross(f.a).norm(), z.dot(f.a));
  const double roll = std::abs(std::asin(std::clamp(R(2, 1), -1.0, 1.0)));
  return {(pt - f.p).norm(), std::max(approach, roll)};
}

Errors poseErrors(const PoseResidual& f, const Joints& q) {
  Eigen::Vector3d pt;
  Eigen::Matrix3d R;
  f.kin->tcpFrameT(f.base_x, q.data(), pt, R);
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

template <typename Functor, int kResiduals, typename ErrorFn>
IkResult runIk(const ArmKinematics& kin, const IkOptions& opt, Functor functor, uint64_t seed,
               const Joints& q_seed, ErrorFn errors) {
  const Joints& lo = kin.qMin();
  const Joints& hi = kin.qMax();

  Joints q;
  for (int i = 0; i < kN; ++i) q[i] = std::clamp(q_seed[i], lo[i], hi[i]);

  // One problem for all starts: only the parameter values change between them, so the problem and
  // the cost function are built once per call, on the stack, without transferring ownership.
  ceres::AutoDiffCostFunction<Functor, kResiduals, kN> cost(&functor, ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::Problem::Options popts;
  popts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popts.enable_fast_removal = false;
  ceres::Problem problem(popts);
  problem.AddResidualBlock(&cost, nullptr, q.data());
  for (int i = 0; i < kN; ++i) {
    problem.SetParameterLowerBound(q.data(), i, lo[i]);
    problem.SetParameterUpperBound(q.data(), i, hi[i]);
  }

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
  // projected onto them). Measured with eight restarts: warm solves 19 -> 15 us, full poses from
  // random seeds 958 -> 960 of 1000, side grasps on the board from the home pose 445 -> 437 of 455
  // (the environment seeds grasps from GraspSeedTable, not from home).
  so.max_num_line_search_step_size_iterations = 0;

  std::mt19937_64 rng(seed);
  IkResult best;
  best.q_rad = q;
  best.position_error_m = std::numeric_limits<double>::infinity();
  best.angle_error_rad = std::numeric_limits<double>::infinity();
  double best_score = std::numeric_limits<double>::infinity();

  // The warm start first with Ceres' TinySolver: the same Levenberg-Marquardt on a fixed-size
  // problem, without the general solver's setup (about 145 allocations and a timer per Solve).
  // It has no bounds, so a result outside the joint limits is solved again below with them.
  {
    ceres::TinySolverAutoDiffFunction<Functor, kResiduals, kN> f(functor);
    ceres::TinySolver<ceres::TinySolverAutoDiffFunction<Functor, kResiduals, kN>> tiny;
    tiny.options.max_num_iterations = opt.max_iterations;
    tiny.options.cost_threshold = 0.5 * r_stop * r_stop;
    tiny.options.function_tolerance = 1e-8;
    tiny.options.gradient_tolerance = 1e-12;
    tiny.options.parameter_tolerance = 1e-10;
    Eigen::Matrix<double, kN, 1> x = Eigen::Map<const Eigen::Matrix<double, kN, 1>>(q.data());
    tiny.Solve(f, &x);
    Joints qt;
    for (int i = 0; i < kN; ++i) qt[i] = x[i];
    if (kin.withinLimits(qt)) {
      const Errors e = errors(functor, qt);
      best.q_rad = qt;
      best.position_error_m = e.position_m;
      best.angle_error_rad = e.angle_rad;
      best.success =
          e.position_m <= opt.position_tolerance_m && e.angle_rad <= opt.angle_tolerance_rad;
      best_score = e.position_m / opt.position_tolerance_m + e.angle_rad / opt.angle_tolerance_rad;
      if (best.success || opt.max_restarts == 0) return best;
    }
  }
  const bool warm_done = best_score < std::numeric_limits<double>::infinity();

  for (int attempt = warm_done ? 1 : 0; attempt <= opt.max_restarts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kN; ++i) {
        const double u = unitInterval(rng);
        q[i] = lo[i] + u * (hi[i] - lo[i]);
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);

    const Errors e = errors(functor, q);
    const bool ok = e.position_m <= opt.position_tolerance_m &&
                    e.angle_rad <= opt.angle_tolerance_rad && kin.withinLimits(q);
    const double score =
        e.position_m / opt.position_tolerance_m + e.angle_rad / opt.angle_tolerance_rad;
    if (ok || score < best_score) {
      best_score = score;
      best.success = ok;
      best.q_rad = q;
      best.position_error_m = e.position_m;
      best.angle_error_rad = e.angle_rad;
      best.restarts_used = attempt;
    }
    if (ok) break;
  }
  return best;
}

}  // namespace

PandaIk::PandaIk(const ArmConfig& arm, const GripperConfig& gripper, IkOptions options)
    : kin_(arm, gripper), options_(options) {}

IkResult PandaIk::solve(const GraspPose& target, double base_x_m,
                        const std::array<double, 7>& q_seed) const {
  GraspResidual f{&kin_, base_x_m, target.tcp_world_m,
                  Eigen::Vector3d(std::cos(target.yaw_rad), std::sin(target.yaw_rad), 0.0)};
  uint64_t h = splitmix64(options_.seed ^ 0x67726173ull);  // "gras"
  for (int k = 0; k < 3; ++k) h = mix(h, target.tcp_world_m[k]);
  h = mix(mix(h, target.yaw_rad), base_x_m);
  return runIk<GraspResidual, 7>(kin_, options_, f, h, q_seed, graspErrors);
}

IkResult PandaIk::solvePose(const Eigen::Isometry3d& tcp_world, double base_x_m,
                            const std::array<double, 7>& q_seed) const {
  PoseResidual f{&kin_, base_x_m, tcp_world.translation(), tcp_world.linear()};
  uint64_t h = splitmix64(options_.seed ^ 0x706f7365ull);  // "pose"
  for (int k = 0; k < 3; ++k) h = mix(h, tcp_world.translation()[k]);
  for (int k = 0; k < 9; ++k) h = mix(h, tcp_world.linear().data()[k]);
  h = mix(h, base_x_m);
  return runIk<PoseResidual, 12>(kin_, options_, f, h, q_seed, poseErrors);
}

}  // namespace ortamp
