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

namespace ortamp {

VfhPlusResult vfhPlus(const ObjectXY& target, double target_radius_m,
                      const std::vector<ObjectXY>& obstacles,
                      const std::vector<double>& obstacle_radius_m, double approach_deg,
                      const VfhPlusParams& p) {
  VfhPlusResult r;
  const int n = std::max(2, p.n_sectors);
  const double d_max = p.d_max_m + p.r_robot_m + p.r_safety_m;
  const double a = 1 + p.b * ((d_max - 1) / 2) * ((d_max - 1) / 2);
  const auto sectorDeg = [&](int j) { return -p.eta_deg + j * 2 * p.eta_deg / (n - 1); };
  const auto wrap = [](double deg) {
    while (deg > 180) deg -= 360;
    while (deg <= -180) deg += 360;
    return deg;
  };
  std::vector<double> beta(obstacles.size()), dist(obstacles.size());
  r.magnitude.assign(static_cast<size_t>(n), 0);
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const double dx = obstacles[i].x_m - target.x_m, dy = obstacles[i].y_m - target.y_m;
    dist[i] = std::hypot(dx, dy);
    beta[i] = wrap(std::atan2(dy, dx) * kDeg - approach_deg);
    if (dist[i] > d_max) continue;
    const double rad =
        p.r_robot_m + p.r_safety_m + obstacle_radius_m[i] + target_radius_m + p.margin_m;
    const double lambda = rad > dist[i] ? 90.0 : std::asin(rad / dist[i]) * kDeg;
    // Python's round() of the authors' code: to nearest, ties to even (nearbyint's default).
    const int h = static_cast<int>(std::nearbyint(p.c * p.c * (a - p.b * dist[i] * dist[i])));
    for (int j = 0; j < n; ++j)
      if (std::abs(wrap(sectorDeg(j) - beta[i])) <= lambda)
        r.magnitude[static_cast<size_t>(j)] += h;
  }
  // The free sector nearest the centre (ties: the lower index, as the authors' sort does).
  int best = -1;
  for (int j = 0; j < n; ++j)
    if (r.magnitude[static_cast<size_t>(j)] == 0 &&
        (best < 0 || std::abs(2 * j - n) < std::abs(2 * best - n)))
      best = j;
  double mid = 0;
  if (best >= 0) {
    r.accessible = true;
    mid = sectorDeg(best);
  } else {
    const int least = *std::min_element(r.magnitude.begin(), r.magnitude.end());
    int lo = n, hi = -1;
    for (int j = 0; j < n; ++j)
      if (r.magnitude[static_cast<size_t>(j)] == least) lo = std::min(lo, j), hi = std::max(hi, j);
    mid = 0.5 * (sectorDeg(lo) + sectorDeg(hi));
  }
  r.direction_deg = mid;
  double nearest = 0;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    if (dist[i] > d_max) continue;
    const double k = std::abs(wrap(mid - beta[i]));
    if (r.in_the_way < 0 || k < nearest) nearest = k, r.in_the_way = static_cast<int>(i);
  }
  return r;
}

std::vector<ObjectXY> othersThan(const std::vector<ObjectXY>& objects, int self,
                                 const std::vector<int>& without,
                                 const std::vector<ObjectXY>& extra) {
  std::vector<ObjectXY> out;
  for (size_t i = 0; i < objects.size(); ++i)
    if (static_cast<int>(i) != self &&
        std::find(without.begin(), without.end(), static_cast<int>(i)) == without.end())
      out.push_back(objects[i]);
  out.insert(out.end(), extra.begin(), extra.end());
  return out;
}

int vfhChainHead(const std::vector<ObjectXY>& objects, double radius_m, int start,
                 const std::vector<int>& removed, double approach_deg, const VfhPlusParams& p) {
  std::vector<int> chain;
  for (int current = start;;) {
    chain.push_back(current);
    std::vector<int> ids;  // the instance ids behind othersThan's order
    for (size_t i = 0; i < objects.size(); ++i)
      if (static_cast<int>(i) != current &&
          std::find(removed.begin(), removed.end(), static_cast<int>(i)) == removed.end())
        ids.push_back(static_cast<int>(i));
    const std::vector<ObjectXY> others = othersThan(objects, current, removed);
    const VfhPlusResult r = vfhPlus(objects[current], radius_m, others,
                                    std::vector<double>(others.size(), radius_m), approach_deg, p);
    if (r.accessible) return current;
    if (r.in_the_way < 0) return -1;
    const int next = ids[static_cast<size_t>(r.in_the_way)];
    if (std::find(chain.begin(), chain.end(), next) != chain.end()) return -1;  // a loop
    current = next;
  }
}

std::vector<int> vfhRemovalOrder(const std::vector<ObjectXY>& objects, double radius_m,
                                 double approach_deg, int limit, const VfhPlusParams& p) {
  std::vector<int> order;
  while (static_cast<int>(order.size()) < limit) {
    const int head = vfhChainHead(objects, radius_m, 0, order, approach_deg, p);
    if (head == 0 || head < 0) break;
    order.push_back(head);
  }
  return order;
}

}  // namespace ortamp
