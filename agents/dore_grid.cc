#include "agents/dore_grid.h"

#include <algorithm>
#include <cmath>

#include "sim/common/errors.h"
#include "sim/task/clear_spot.h"

namespace ortamp::dore {

Grid Grid::fromObservation(const Observation& o, double cell_m, double placement_gap_m,
                           double corridor_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m))
    throw UserError("dore: cell_m must be a positive length in metres");
  if (!(placement_gap_m >= 0)) throw UserError("dore: placement_gap_m must be >= 0");
  if (!(corridor_m >= 0 && corridor_m < 1)) throw UserError("dore: corridor_m must be in [0, 1) m");
  Grid g;
  g.ws_x_min_m = o.workspace_x_min_m;
  g.ws_x_max_m = o.workspace_x_max_m;
  g.ws_y_min_m = o.workspace_y_min_m;
  g.ws_y_max_m = o.workspace_y_max_m;
  g.place_x_min_m = o.place_x_min_m;
  g.place_x_max_m = o.place_x_max_m;
  g.place_y_min_m = o.place_y_min_m;
  g.place_y_max_m = o.place_y_max_m;
  g.cell_m = cell_m;
  // A cell that the range only grazes (by float rounding) is not a cell.
  g.rows = static_cast<int>(std::ceil((g.place_x_max_m - g.place_x_min_m) / cell_m - 1e-9));
  g.cols = static_cast<int>(std::ceil((g.place_y_max_m - g.place_y_min_m) / cell_m - 1e-9));
  if (g.rows < 1 || g.cols < 1 || g.rows * g.cols > 4096)
    throw UserError("dore: cell_m " + std::to_string(cell_m) + " gives a " +
                    std::to_string(g.rows) + " x " + std::to_string(g.cols) +
                    " grid (1 to 4096 cells allowed)");
  g.object_radius_m = o.object_radius_m;
  g.placement_gap_m = placement_gap_m;
  g.corridor_m = corridor_m;
  return g;
}

int Grid::cellOf(const ObjectXY& p) const {
  const int r =
      std::clamp(static_cast<int>(std::floor((p.x_m - place_x_min_m) / cell_m)), 0, rows - 1);
  const int c =
      std::clamp(static_cast<int>(std::floor((p.y_m - place_y_min_m) / cell_m)), 0, cols - 1);
  return r * cols + c;
}

ObjectXY Grid::cellCentre(int cell) const {
  return {place_x_min_m + (cell / cols + 0.5) * cell_m,
          place_y_min_m + (cell % cols + 0.5) * cell_m};
}

std::vector<ObjectXY> Grid::positions(const std::vector<float>& state) const {
  std::vector<ObjectXY> out(state.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) {
    const double ux = static_cast<double>(state[2 * i]), uy = static_cast<double>(state[2 * i + 1]);
    out[i].x_m = ws_x_min_m + 0.5 * (ux + 1.0) * (ws_x_max_m - ws_x_min_m);
    out[i].y_m = ws_y_min_m + 0.5 * (uy + 1.0) * (ws_y_max_m - ws_y_min_m);
  }
  return out;
}

void drawImage(const Grid& g, const std::vector<ObjectXY>& objects, int chosen, float* out) {
  const int plane = g.cells();
  const int object_channels = chosen >= 0 ? 3 : 2;
  std::fill(out, out + (object_channels + 2) * plane, 0.0f);
  float* offset_x = out + object_channels * plane;
  float* offset_y = offset_x + plane;
  for (size_t i = 0; i < objects.size(); ++i) {
    const int cell = g.cellOf(objects[i]);
    out[(i == 0 ? plane : 0) + cell] += 1.0f;
    const ObjectXY centre = g.cellCentre(cell);
    // Clamped: a centre on the range's edge may lie past the last cell's half.
    offset_x[cell] =
        static_cast<float>(std::clamp(2 * (objects[i].x_m - centre.x_m) / g.cell_m, -1.0, 1.0));
    offset_y[cell] =
        static_cast<float>(std::clamp(2 * (objects[i].y_m - centre.y_m) / g.cell_m, -1.0, 1.0));
  }
  if (chosen >= 0) out[2 * plane + g.cellOf(objects[static_cast<size_t>(chosen)])] = 1.0f;
  float* x = offset_y + plane;
  float* y = x + plane;
  for (int cell = 0; cell < plane; ++cell) {
    const ObjectXY centre = g.cellCentre(cell);
    x[cell] = static_cast<float>(
        2 * (centre.x_m - g.place_x_min_m) / (g.place_x_max_m - g.place_x_min_m) - 1);
    y[cell] = static_cast<float>(
        2 * (centre.y_m - g.place_y_min_m) / (g.place_y_max_m - g.place_y_min_m) - 1);
  }
}

int objectInCell(const Grid& g, const std::vector<ObjectXY>& objects, int cell) {
  for (size_t i = 0; i < objects.size(); ++i)
    if (g.cellOf(objects[i]) == cell) return static_cast<int>(i);
  return -1;
}

std::vector<char> objectMask(const Grid& g, const std::vector<ObjectXY>& objects) {
  std::vector<char> mask(static_cast<size_t>(g.cells()), 0);
  for (const ObjectXY& p : objects) mask[static_cast<size_t>(g.cellOf(p))] = 1;
  return mask;
}

std::optional<ObjectXY> placementSpot(const Grid& g, const std::vector<ObjectXY>& objects,
                                      int chosen, int cell) {
  const double apart = 2 * g.object_radius_m + g.placement_gap_m;
  const double eps = 1e-9;
  const ObjectXY c = g.cellCentre(cell);
  if (c.x_m < g.place_x_min_m - eps || c.x_m > g.place_x_max_m + eps ||
      c.y_m < g.place_y_min_m - eps || c.y_m > g.place_y_max_m + eps)
    return std::nullopt;
  bool free = true;
  for (size_t i = 0; i < objects.size() && free; ++i) {
    const double d = std::hypot(c.x_m - objects[i].x_m, c.y_m - objects[i].y_m);
    // eps: a spot exactly at the gap is clear (cell centres carry rounding).
    free = static_cast<int>(i) == chosen ? d >= 2 * g.object_radius_m - eps : d >= apart - eps;
  }
  if (free) return c;
  if (!g.place_in_cell) return std::nullopt;
  const double half = 0.5 * g.cell_m;
  const SpotBox in_cell{
      std::max(c.x_m - half, g.place_x_min_m), std::min(c.x_m + half, g.place_x_max_m),
      std::max(c.y_m - half, g.place_y_min_m), std::min(c.y_m + half, g.place_y_max_m)};
  if (!(in_cell.x_min_m <= in_cell.x_max_m && in_cell.y_min_m <= in_cell.y_max_m))
    return std::nullopt;
  // Only the objects within `apart` of the cell can rule out a point of it, and one whose circle
  // holds the whole cell rules out all of them: the same spot as the search over every object,
  // for a fraction of its cost (act searches every blocked cell of a mask).
  std::vector<ObjectXY> near;
  for (const ObjectXY& o : objects) {
    const double dx = std::max({in_cell.x_min_m - o.x_m, 0.0, o.x_m - in_cell.x_max_m}),
                 dy = std::max({in_cell.y_min_m - o.y_m, 0.0, o.y_m - in_cell.y_max_m});
    if (dx * dx + dy * dy > (apart + eps) * (apart + eps)) continue;
    const double far_x = std::max(o.x_m - in_cell.x_min_m, in_cell.x_max_m - o.x_m),
                 far_y = std::max(o.y_m - in_cell.y_min_m, in_cell.y_max_m - o.y_m);
    if (far_x * far_x + far_y * far_y < (apart - eps) * (apart - eps)) return std::nullopt;
    near.push_back(o);
  }
  return nearestClearSpot(near, c, apart, in_cell);
}

std::vector<char> placementMask(const Grid& g, const std::vector<ObjectXY>& objects, int chosen) {
  std::vector<char> mask(static_cast<size_t>(g.cells()), 0);
  for (int cell = 0; cell < g.cells(); ++cell)
    mask[static_cast<size_t>(cell)] = placementSpot(g, objects, chosen, cell) ? 1 : 0;
  if (g.corridor_m > 0) {
    const ObjectXY& t = objects[0];
    std::vector<char> outside = mask;
    for (int cell = 0; cell < g.cells(); ++cell) {
      const ObjectXY c = g.cellCentre(cell);
      if (c.x_m < t.x_m && std::abs(c.y_m - t.y_m) < g.corridor_m)
        outside[static_cast<size_t>(cell)] = 0;
    }
    if (std::find(outside.begin(), outside.end(), 1) != outside.end()) return outside;
  }
  return mask;
}

}  // namespace ortamp::dore
