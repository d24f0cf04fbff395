#include "agents/obstacle_order.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ortamp {

double wayInDistance(const ObjectXY& target, const ObjectXY& obstacle) {
  const double dy = obstacle.y_m - target.y_m;
  if (obstacle.x_m <= target.x_m) return std::abs(dy);  // in front: beside the ray
  return std::hypot(obstacle.x_m - target.x_m, dy);     // behind: from the target itself
}

std::vector<int> wayInOrder(const Observation& obs) {
  const size_t n = obs.positions.size();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n < 3) return order;
  std::vector<double> dist(n, 0.0);
  for (size_t i = 1; i < n; ++i) dist[i] = wayInDistance(obs.positions[0], obs.positions[i]);
  std::stable_sort(order.begin() + 1, order.end(), [&](int a, int b) {
    return dist[static_cast<size_t>(a)] < dist[static_cast<size_t>(b)];
  });
  return order;
}

}  // namespace ortamp
