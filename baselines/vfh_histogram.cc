#include "baselines/vfh_histogram.h"

#include <algorithm>
#include <cmath>

namespace ortamp {
namespace {

constexpr double kDeg = 180.0 / M_PI;

struct Polar {
  double beta_deg, lambda_deg, d;
};

// Direction and half-width of obstacle j seen from the target, 0 deg towards the robot.
Polar polar(const std::vector<ObjectXY>& o, size_t j, const ObjectXY& robot, const VfhParams& p) {
  const double ref = std::atan2(robot.y_m - o[0].y_m, robot.x_m - o[0].x_m);
  const double dx = o[j].x_m - o[0].x_m, dy = o[j].y_m - o[0].y_m;
  double beta = (std::atan2(dy, dx) - ref) * kDeg;
  while (beta > 180) beta -= 360;
  while (beta <= -180) beta += 360;
  const double d = std::hypot(dx, dy);
  const double r = p.r_gripper_m + p.r_safety_m + 2 * p.r_object_m;
  const double lambda = r >= d ? 90.0 : std::asin(r / d) * kDeg;
  return {beta, lambda, d};
}

}  // namespace

VfhHistogram vfhHistogram(const std::vector<ObjectXY>& objects, const ObjectXY& robot,
                          const std::vector<bool>& ignore, const VfhParams& p) {
  VfhHistogram h;
  h.magnitude.assign(360, 0.0);
  const double b = p.a / (p.d_max_m * p.d_max_m);
  for (size_t j = 1; j < objects.size(); ++j) {
    if (j < ignore.size() && ignore[j]) continue;
    const Polar q = polar(objects, j, robot, p);
    if (q.d > p.d_max_m) continue;
    const double mag = p.c * p.c * (p.a - b * q.d * q.d);
    const int lo = static_cast<int>(std::floor(q.beta_deg - q.lambda_deg));
    const int hi = static_cast<int>(std::ceil(q.beta_deg + q.lambda_deg));
    for (int k = lo; k <= hi; ++k) h.magnitude[static_cast<size_t>(((k % 360) + 540) % 360)] += mag;
  }
  return h;
}

bool vfhBestFreeSector(const VfhHistogram& h, const VfhParams& p, int* sector_deg) {
  const int eta = static_cast<int>(std::floor(p.eta_deg));
  for (int off = 0; off <= eta; ++off)
    for (int s : {off, -off})
      if (h.at(s) <= p.threshold) {
        *sector_deg = s;
        return true;
      }
  return false;
}

std::vector<int> vfhBlockers(const std::vector<ObjectXY>& objects, const ObjectXY& robot,
                             const std::vector<bool>& ignore, const VfhParams& p) {
  std::vector<std::pair<double, int>> found;
  for (size_t j = 1; j < objects.size(); ++j) {
    if (j < ignore.size() && ignore[j]) continue;
    const Polar q = polar(objects, j, robot, p);
    if (q.d > p.d_max_m) continue;
    if (std::abs(q.beta_deg) - q.lambda_deg <= p.eta_deg)
      found.push_back({std::max(0.0, std::abs(q.beta_deg) - q.lambda_deg), static_cast<int>(j)});
  }
  std::stable_sort(found.begin(), found.end());
  std::vector<int> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

}  // namespace ortamp
