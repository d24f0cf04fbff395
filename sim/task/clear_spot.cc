#include "sim/task/clear_spot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/common/errors.h"

namespace ortamp {
namespace {

// Candidates on a circle sit this far outside it, so rounding never puts them back inside.
constexpr double kOutward = 1e-9;

double squaredDistance(const ObjectXY& a, const ObjectXY& b) {
  const double dx = a.x_m - b.x_m, dy = a.y_m - b.y_m;
  return dx * dx + dy * dy;
}

}  // namespace

std::optional<ObjectXY> nearestClearSpot(const std::vector<ObjectXY>& others,
                                         const ObjectXY& wanted, double min_distance_m,
                                         const SpotBox& box, const std::vector<SpotBox>& keep_out) {
  if (!std::isfinite(min_distance_m) || min_distance_m < 0)
    throw UserError("nearestClearSpot: min_distance_m must be finite and non-negative, got " +
                    std::to_string(min_distance_m));
  if (!(box.x_min_m <= box.x_max_m && box.y_min_m <= box.y_max_m))
    throw UserError("nearestClearSpot: the spot box is empty");
  for (const SpotBox& k : keep_out)
    if (!(k.x_min_m <= k.x_max_m && k.y_min_m <= k.y_max_m))
      throw UserError("nearestClearSpot: a keep-out box is empty");
  const double d2_min = min_distance_m * min_distance_m;
  const double radius = min_distance_m + kOutward;
  const auto inBox = [&](const ObjectXY& p) {
    return p.x_m >= box.x_min_m && p.x_m <= box.x_max_m && p.y_m >= box.y_min_m &&
           p.y_m <= box.y_max_m;
  };
  const auto clear = [&](const ObjectXY& p) {
    for (const ObjectXY& o : others)
      if (squaredDistance(p, o) < d2_min) return false;
    for (const SpotBox& k : keep_out)
      if (p.x_m > k.x_min_m && p.x_m < k.x_max_m && p.y_m > k.y_min_m && p.y_m < k.y_max_m)
        return false;
    return true;
  };

  const ObjectXY start{std::clamp(wanted.x_m, box.x_min_m, box.x_max_m),
                       std::clamp(wanted.y_m, box.y_min_m, box.y_max_m)};
  if (start == wanted && clear(wanted)) return wanted;

  // Which candidate wins does not depend on the order they are tried in beyond ties (the first
  // of equal distance wins, as below). So a bound first: the nearest clear radial projection
  // onto a circle, itself a candidate tried again below, so the answer is at most that far away.
  // A candidate, or a whole group of them (an edge's row of corners, a circle's points), that is
  // farther than the bound or the best so far is skipped before its clear() test: the same
  // answer, bit for bit, for a fraction of the tests (in bench_micro ~3000 candidates at N = 15
  // with the way-in strips, most of them far away).
  const auto radialPoints = [&](const ObjectXY& c, auto&& use) {
    const double dx = wanted.x_m - c.x_m, dy = wanted.y_m - c.y_m, len = std::hypot(dx, dy);
    if (len > 0) {
      use(ObjectXY{c.x_m + radius * dx / len, c.y_m + radius * dy / len});
    } else {  // any direction when it is the centre
      for (const auto& [ux, uy] : {std::pair{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}})
        use(ObjectXY{c.x_m + radius * ux, c.y_m + radius * uy});
    }
  };
  double bound_d2 = std::numeric_limits<double>::infinity();
  for (const ObjectXY& c : others)
    radialPoints(c, [&](const ObjectXY& p) {
      const double d2 = squaredDistance(p, wanted);
      if (d2 < bound_d2 && inBox(p) && clear(p)) bound_d2 = d2;
    });

  std::optional<ObjectXY> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  // Farther than this, nothing can win: the bound is a clear candidate still to come, or met.
  const auto limit = [&] { return std::min(bound_d2, best_d2); };
  const auto consider = [&](const ObjectXY& p) {
    if (!inBox(p)) return;
    const double d2 = squaredDistance(p, wanted);
    if (d2 < best_d2 && d2 <= bound_d2 && clear(p)) {
      best_d2 = d2;
      best = p;
    }
  };
  // A lower bound on the squared distance from `wanted` to a point of circle c, less a margin
  // for the rounding of the points computed on it.
  const auto circleFloorD2 = [&](const ObjectXY& c) {
    const double gap = std::abs(std::sqrt(squaredDistance(c, wanted)) - radius) - 1e-7;
    return gap > 0 ? gap * gap : 0.0;
  };

  // The edges, as lines x = const and y = const: the box's and the keep-out boxes'.
  // An edge outside the box gives no candidate inside it: left out.
  std::vector<double> xs{box.x_min_m, box.x_max_m}, ys{box.y_min_m, box.y_max_m};
  for (const SpotBox& k : keep_out) {
    for (double x : {k.x_min_m, k.x_max_m})
      if (x > box.x_min_m && x < box.x_max_m) xs.push_back(x);
    for (double y : {k.y_min_m, k.y_max_m})
      if (y > box.y_min_m && y < box.y_max_m) ys.push_back(y);
  }
  // The clamped point, the projections onto the edges, and where two edges meet.
  consider(start);
  for (double x : xs) {
    // Every candidate of this row is at least |x - wanted.x| away (the same rounding as d2's).
    if ((x - wanted.x_m) * (x - wanted.x_m) > limit()) continue;
    consider({x, wanted.y_m});
    consider({x, start.y_m});
    for (double y : ys) consider({x, y});
  }
  for (double y : ys) {
    if ((y - wanted.y_m) * (y - wanted.y_m) > limit()) continue;
    consider({wanted.x_m, y});
    consider({start.x_m, y});
  }

  for (size_t i = 0; i < others.size(); ++i) {
    const ObjectXY& c = others[i];
    if (circleFloorD2(c) > limit()) continue;  // every candidate below lies on this circle
    radialPoints(c, consider);
    // Where the circle crosses the edges.
    for (double x : xs) {
      const double h2 = radius * radius - (x - c.x_m) * (x - c.x_m);
      if (h2 < 0) continue;
      const double h = std::sqrt(h2);
      consider({x, c.y_m + h});
      consider({x, c.y_m - h});
    }
    for (double y : ys) {
      const double h2 = radius * radius - (y - c.y_m) * (y - c.y_m);
      if (h2 < 0) continue;
      const double h = std::sqrt(h2);
      consider({c.x_m + h, y});
      consider({c.x_m - h, y});
    }
    // Where it crosses another circle.
    for (size_t j = i + 1; j < others.size(); ++j) {
      const ObjectXY& e = others[j];
      const double ex = e.x_m - c.x_m, ey = e.y_m - c.y_m, d = std::hypot(ex, ey);
      if (d == 0 || d > 2 * radius) continue;
      const double h = std::sqrt(std::max(0.0, radius * radius - 0.25 * d * d));
      const ObjectXY mid{c.x_m + 0.5 * ex, c.y_m + 0.5 * ey};
      consider({mid.x_m - h * ey / d, mid.y_m + h * ex / d});
      consider({mid.x_m + h * ey / d, mid.y_m - h * ex / d});
    }
  }
  return best;
}

}  // namespace ortamp
