// The grid map DORE (Cheong et al. 2021) plans on, kept free of LibTorch so it can be tested
// alone: the workspace cut into square cells, the occupancy images the two Q-networks read, and
// the masks of what each may choose.
//
//   the grid covers the placement range (the board where a relocation may put an object's centre,
//   which holds every generated object's centre too); rows along x (depth, from the front), columns
//   along y; cell (r, c) has index r * cols + c;
//   channel 0: obstacles (a 1 in the cell of each obstacle's centre), channel 1: the target,
//   channel 2 (the placement network only): the object chosen to move; then two offset channels:
//   where in its cell an object's centre lies (x and y from the cell's centre, in half cells,
//   so in [-1, 1]), since whether the fingers fit beside a neighbour turns on a centimetre and a
//   cell is 8; then two coordinate channels (CoordConv, Liu et al. 2018): each cell centre's x and
//   y, scaled to [-1, 1] over the placement range. A convolution alone is blind to where a cell
//   is, and what the nominal base reaches depends on it (about two thirds of the board,
//   results/calibration).
//
// Objects are known from the 2N-float state alone (the inverse of the Env's normalisation), so
// the replay buffer stores states, not images.
#pragma once

#include <optional>
#include <vector>

#include "sim/task/env.h"

namespace ortamp::dore {

struct Grid {
  // The workspace, which the state's normalisation refers to.
  double ws_x_min_m = 0, ws_x_max_m = 0, ws_y_min_m = 0, ws_y_max_m = 0;
  // The placement range; the grid starts at its corner.
  double place_x_min_m = 0, place_x_max_m = 0, place_y_min_m = 0, place_y_max_m = 0;
  double cell_m = 0;
  int rows = 0, cols = 0;  // ceil(range / cell) along x and y
  double object_radius_m = 0;
  double placement_gap_m = 0;  // free gap a placement keeps to every other object
  double corridor_m = 0;  // half-width of the target's way in kept free of placements (0: none)
  // Where in a placement cell the object goes: false, its centre only; true, the centre or, when
  // that is not clear, the clear spot nearest to it inside the cell (placementSpot).
  bool place_in_cell = false;

  int cells() const { return rows * cols; }
  // Throws UserError for a cell size that is not positive or gives more than 4096 cells, a negative
  // gap, or a corridor outside [0, 1) m.
  static Grid fromObservation(const Observation& o, double cell_m, double placement_gap_m,
                              double corridor_m = 0);

  // The cell holding a point (clamped to the grid).
  int cellOf(const ObjectXY& p) const;
  ObjectXY cellCentre(int cell) const;
  // Positions (metres) of the state's objects, in the state's order (target first).
  std::vector<ObjectXY> positions(const std::vector<float>& state) const;
};

// Channels of the image network 1 reads (placement = false) or network 2 (placement = true).
constexpr int imageChannels(bool placement) { return (placement ? 3 : 2) + 4; }

// One image, written at `out` (imageChannels(chosen >= 0) x rows x cols floats): the object
// channels (with `chosen` >= 0: the object at that state index in channel 2), then the offsets,
// then the coordinates.
void drawImage(const Grid& g, const std::vector<ObjectXY>& objects, int chosen, float* out);

// The state index of the object whose centre lies in `cell` (the first in the numbering, so the
// nearest to the robot where two share a cell), or -1.
int objectInCell(const Grid& g, const std::vector<ObjectXY>& objects, int cell);

// Which object may be chosen: the cells holding an object's centre.
std::vector<char> objectMask(const Grid& g, const std::vector<ObjectXY>& objects);

// Where in `cell` object `chosen` goes, or nullopt when nowhere: the cell's centre when it is
// inside the placement range, clear of every other object by 2 r + placement_gap_m and not within
// 2 r of where the object stands (a move that moves nothing). Otherwise, with place_in_cell and
// the centre inside the range, the point of the cell (within the range) nearest to the centre
// that keeps 2 r + placement_gap_m to every object, the one moved included (sim/task/clear_spot.h).
// On a crowded board (N = 15) few cell centres are clear though most cells have room.
std::optional<ObjectXY> placementSpot(const Grid& g, const std::vector<ObjectXY>& objects,
                                      int chosen, int cell);

// Where object `chosen` may go: the cells with a placementSpot; with corridor_m > 0 also not in
// the target's way in (the cell's centre in front of the target's centre, less than corridor_m
// from its line along x), unless that leaves no free cell (the agent's masking of cells already
// tried comes after, so a state whose cells outside the corridor were all tried moves on to
// another object). May be all zeros.
std::vector<char> placementMask(const Grid& g, const std::vector<ObjectXY>& objects, int chosen);

}  // namespace ortamp::dore
