// nearestClearSpot against hand-solved geometry and against a fine grid search.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/common/errors.h"
#include "sim/task/clear_spot.h"

namespace ortamp {
namespace {

const SpotBox kBox{-1.0, 1.0, -1.0, 1.0};

double apart(const ObjectXY& a, const ObjectXY& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

TEST(ClearSpot, AClearSpotIsKept) {
  const auto s = nearestClearSpot({{0.5, 0.5}}, {-0.2, -0.3}, 0.1, kBox);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(*s, (ObjectXY{-0.2, -0.3}));
}

TEST(ClearSpot, InsideOneCircleMovesRadiallyOut) {
  // Wanted 0.03 right of a centre, keep-out radius 0.1: the answer is 0.1 right of the centre.
  const auto s = nearestClearSpot({{0.2, 0.1}}, {0.23, 0.1}, 0.1, kBox);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->x_m, 0.3, 1e-8);
  EXPECT_NEAR(s->y_m, 0.1, 1e-8);
}

TEST(ClearSpot, InTheLensOfTwoCirclesGoesToWhereTheyCross) {
  // Circles of radius 1 at (-0.5, 0) and (0.5, 0) in a large box: from the origin the nearest
  // free points are their crossings (0, +-sqrt(0.75)); pushing out along x lands in the other.
  const auto s = nearestClearSpot({{-0.5, 0}, {0.5, 0}}, {0, 0}, 1.0, {-5, 5, -5, 5});
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->x_m, 0.0, 1e-8);
  EXPECT_NEAR(std::abs(s->y_m), std::sqrt(0.75), 1e-8);
}

TEST(ClearSpot, TheBoxCutsTheCircle) {
  // A circle of radius 0.5 at (0.8, 0.8): from (0.9, 0.9) the radial exit leaves the box, so the
  // answer is where the circle meets an edge, x = 1 at y = 0.8 - sqrt(0.25 - 0.04) or the mirror.
  const auto s = nearestClearSpot({{0.8, 0.8}}, {0.9, 0.9}, 0.5, kBox);
  ASSERT_TRUE(s.has_value());
  const double h = std::sqrt(0.25 - 0.04);
  const bool on_right = std::abs(s->x_m - 1.0) < 1e-8 && std::abs(s->y_m - (0.8 - h)) < 1e-8;
  const bool on_top = std::abs(s->y_m - 1.0) < 1e-8 && std::abs(s->x_m - (0.8 - h)) < 1e-8;
  EXPECT_TRUE(on_right || on_top) << s->x_m << ", " << s->y_m;
}

TEST(ClearSpot, AWantedSpotOutsideTheBoxIsClampedFirst) {
  const auto s = nearestClearSpot({}, {3.0, -0.5}, 0.1, kBox);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(*s, (ObjectXY{1.0, -0.5}));
}

TEST(ClearSpot, AFullBoardHasNone) {
  EXPECT_FALSE(nearestClearSpot({{0, 0}}, {0.5, 0.5}, 2.0, kBox).has_value());
}

TEST(ClearSpot, AKeepOutBoxPushesToItsNearestEdge) {
  // A corridor x < 0.2, |y| < 0.3 with nothing else on the board: from (-0.5, 0.25) the nearest
  // allowed point is on its side y = 0.3, 0.05 away (its far end x = 0.2 is 0.7 away).
  const std::vector<SpotBox> corridor{{-2.0, 0.2, -0.3, 0.3}};
  const auto side = nearestClearSpot({}, {-0.5, 0.25}, 0.1, kBox, corridor);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->x_m, -0.5, 1e-12);
  EXPECT_NEAR(side->y_m, 0.3, 1e-12);
  // With a circle of radius 0.1 at (-0.5, 0.35) the side's point (-0.5, 0.3) is taken, so the
  // answer is where the circle meets the edge y = 0.3, 0.1 away (the other side is 0.55 away).
  const auto s = nearestClearSpot({{-0.5, 0.35}}, {-0.5, 0.25}, 0.1, kBox, corridor);
  ASSERT_TRUE(s.has_value());
  const double h = std::sqrt(0.01 - 0.05 * 0.05);
  EXPECT_NEAR(s->y_m, 0.3, 1e-8);
  EXPECT_NEAR(std::abs(s->x_m + 0.5), h, 1e-8);
  // A spot outside the corridor is kept; one on its edge too (the box is open).
  EXPECT_EQ(*nearestClearSpot({}, {0.5, 0.0}, 0.1, kBox, corridor), (ObjectXY{0.5, 0.0}));
  EXPECT_EQ(*nearestClearSpot({}, {0.0, 0.3}, 0.1, kBox, corridor), (ObjectXY{0.0, 0.3}));
  // A keep-out box past the whole board leaves nothing.
  EXPECT_FALSE(nearestClearSpot({}, {0, 0}, 0.1, kBox, {{-2, 2, -2, 2}}).has_value());
}

TEST(ClearSpot, BadArgumentsAreUserErrors) {
  EXPECT_THROW(nearestClearSpot({}, {0, 0}, -0.1, kBox), UserError);
  EXPECT_THROW(nearestClearSpot({}, {0, 0}, NAN, kBox), UserError);
  EXPECT_THROW(nearestClearSpot({}, {0, 0}, 0.1, {1, -1, 0, 1}), UserError);
  EXPECT_THROW(nearestClearSpot({}, {0, 0}, 0.1, kBox, {{0, 1, 1, 0}}), UserError);
}

bool insideOpen(const ObjectXY& p, const SpotBox& k) {
  return p.x_m > k.x_min_m && p.x_m < k.x_max_m && p.y_m > k.y_min_m && p.y_m < k.y_max_m;
}

// Random boards, two in three with one or two keep-out boxes (strips from an edge): the answer is
// clear, in the box, and no farther than the best point of a grid of 2 mm (up to that grid's
// spacing).
TEST(ClearSpot, MatchesAGridSearchOnRandomBoards) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(-0.4, 0.4), y(-0.2, 0.2), w(0.02, 0.12);
  const SpotBox box{-0.355, 0.355, -0.155, 0.155};
  const double keep_out = 0.08, step = 0.002;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<ObjectXY> others(static_cast<size_t>(4 + trial % 11));
    for (ObjectXY& o : others) o = {x(rng), y(rng)};
    const ObjectXY wanted{x(rng), y(rng)};
    std::vector<SpotBox> boxes;
    for (int k = 0; k < trial % 3; ++k) {
      const double cy = y(rng), half = w(rng), edge = x(rng);
      boxes.push_back(k == 0 ? SpotBox{-1.0, edge, cy - half, cy + half}
                             : SpotBox{edge, 1.0, cy - half, cy + half});
    }
    double grid_best = INFINITY;
    for (double gx = box.x_min_m; gx <= box.x_max_m + 1e-12; gx += step)
      for (double gy = box.y_min_m; gy <= box.y_max_m + 1e-12; gy += step) {
        bool free = true;
        for (const ObjectXY& o : others) free = free && apart({gx, gy}, o) >= keep_out;
        for (const SpotBox& k : boxes) free = free && !insideOpen({gx, gy}, k);
        if (free) grid_best = std::min(grid_best, apart({gx, gy}, wanted));
      }
    const auto s = nearestClearSpot(others, wanted, keep_out, box, boxes);
    ASSERT_EQ(s.has_value(), std::isfinite(grid_best)) << "trial " << trial;
    if (!s) continue;
    for (const ObjectXY& o : others) EXPECT_GE(apart(*s, o), keep_out) << "trial " << trial;
    for (const SpotBox& k : boxes) EXPECT_FALSE(insideOpen(*s, k)) << "trial " << trial;
    EXPECT_GE(s->x_m, box.x_min_m);
    EXPECT_LE(s->x_m, box.x_max_m);
    EXPECT_GE(s->y_m, box.y_min_m);
    EXPECT_LE(s->y_m, box.y_max_m);
    EXPECT_LE(apart(*s, wanted), grid_best + 1e-12) << "trial " << trial;
    EXPECT_GE(apart(*s, wanted), grid_best - step) << "trial " << trial;
  }
}

}  // namespace
}  // namespace ortamp
