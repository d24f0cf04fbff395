// DORE: the grid map against known values (sizes, cells, images, masks), the agent's refusals and
// files, its evaluation memory, and its training's repeatability through the shared loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agents/dore_grid.h"
#include "agents/learning/learning_agent.h"
#include "agents/learning/trainer.h"
#include "sim/task/clear_spot.h"
#include "sim/task/env.h"
#include "sim/task/observation_view.h"
#include "tests/learned_agent_support.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::expectUserError;

using testing_support::readAll;

std::unique_ptr<LearningAgent> makeDore() { return testing_support::makeLearned("dore"); }

class DoreGrid : public ::testing::Test {
 protected:
  DoreGrid() : env_(std::make_shared<const World>(testing_support::defaultScene(), 5)) {}
  Env env_;
};

// The default scene's placement range is the 0.4 x 0.8 m board less 0.045 m (radius + clearance)
// on every side: 0.31 x 0.71 m, so 0.08 m cells give 4 x 9 and 0.04 m cells 8 x 18.
TEST_F(DoreGrid, SizesAndCellsOnTheDefaultScene) {
  const Observation o = env_.reset(3);
  const dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.01);
  EXPECT_NEAR(g.place_x_max_m - g.place_x_min_m, 0.31, 1e-9);
  EXPECT_NEAR(g.place_y_max_m - g.place_y_min_m, 0.71, 1e-9);
  EXPECT_EQ(g.rows, 4);
  EXPECT_EQ(g.cols, 9);
  const dore::Grid fine = dore::Grid::fromObservation(o, 0.04, 0.01);
  EXPECT_EQ(fine.rows, 8);
  EXPECT_EQ(fine.cols, 18);
  // Cell 10 is row 1, column 1: its centre 1.5 cells from the range's corner on both axes.
  const ObjectXY c = g.cellCentre(10);
  EXPECT_NEAR(c.x_m, g.place_x_min_m + 0.12, 1e-12);
  EXPECT_NEAR(c.y_m, g.place_y_min_m + 0.12, 1e-12);
  for (int cell = 0; cell < g.cells(); ++cell) EXPECT_EQ(g.cellOf(g.cellCentre(cell)), cell);
  EXPECT_EQ(g.cellOf({-5.0, -5.0}), 0);  // clamped
  EXPECT_EQ(g.cellOf({5.0, 5.0}), g.cells() - 1);
  expectUserError([&] { dore::Grid::fromObservation(o, 0.0, 0.01); }, "cell_m");
  expectUserError([&] { dore::Grid::fromObservation(o, 0.001, 0.01); }, "4096 cells");
}

TEST_F(DoreGrid, PositionsFromTheStateImagesAndMasks) {
  const Observation o = env_.reset(7);
  const dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.01);
  const std::vector<ObjectXY> p = g.positions(o.state);
  ASSERT_EQ(p.size(), o.positions.size());
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(p[i].x_m, o.positions[i].x_m, 1e-6);  // the state is float
    EXPECT_NEAR(p[i].y_m, o.positions[i].y_m, 1e-6);
  }
  ASSERT_EQ(dore::imageChannels(true), 7);
  ASSERT_EQ(dore::imageChannels(false), 6);
  std::vector<float> image(static_cast<size_t>(7 * g.cells()));
  dore::drawImage(g, o.positions, 2, image.data());
  // The coordinate channels: cell 0's centre is 0.04 m into the 0.31 x 0.71 m range on both
  // axes, the last cell's 0.04 m short of the far end along y and 0.03 m short along x (4 rows of
  // 0.08 m cover 0.32 m).
  const auto at = [&](int channel, int cell) {
    return image[static_cast<size_t>(channel * g.cells() + cell)];
  };
  EXPECT_NEAR(at(5, 0), 2 * 0.04 / 0.31 - 1, 1e-6);
  EXPECT_NEAR(at(6, 0), 2 * 0.04 / 0.71 - 1, 1e-6);
  EXPECT_NEAR(at(5, g.cells() - 1), 2 * 0.28 / 0.31 - 1, 1e-6);
  EXPECT_NEAR(at(6, g.cells() - 1), 2 * 0.68 / 0.71 - 1, 1e-6);
  EXPECT_NEAR(at(6, 4), 2 * 0.36 / 0.71 - 1, 1e-6);  // column 4 of 9
  // The offsets: each object's centre from its cell's centre, in half cells; 0 where no object.
  int empty_cells = 0;
  for (int cell = 0; cell < g.cells(); ++cell)
    if (dore::objectInCell(g, o.positions, cell) < 0) {
      ++empty_cells;
      EXPECT_EQ(at(3, cell), 0.0f);
      EXPECT_EQ(at(4, cell), 0.0f);
    }
  EXPECT_GE(empty_cells, g.cells() - 5);
  for (const ObjectXY& object : o.positions) {
    const int cell = g.cellOf(object);
    const ObjectXY centre = g.cellCentre(cell);
    EXPECT_NEAR(at(3, cell), (object.x_m - centre.x_m) / 0.04, 1e-6);
    EXPECT_NEAR(at(4, cell), (object.y_m - centre.y_m) / 0.04, 1e-6);
  }
  std::vector<float> small(static_cast<size_t>(6 * g.cells()));
  dore::drawImage(g, o.positions, -1, small.data());
  EXPECT_EQ(small[static_cast<size_t>(4 * g.cells())], at(5, 0));  // no channel 2 before them
  float obstacles = 0, target = 0, chosen = 0;
  for (int c = 0; c < g.cells(); ++c) {
    obstacles += image[static_cast<size_t>(c)];
    target += image[static_cast<size_t>(g.cells() + c)];
    chosen += image[static_cast<size_t>(2 * g.cells() + c)];
  }
  EXPECT_EQ(obstacles, 4);
  EXPECT_EQ(target, 1);
  EXPECT_EQ(chosen, 1);
  EXPECT_EQ(image[static_cast<size_t>(g.cells() + g.cellOf(o.positions[0]))], 1.0f);
  EXPECT_EQ(image[static_cast<size_t>(2 * g.cells() + g.cellOf(o.positions[2]))], 1.0f);
  const std::vector<char> objects = dore::objectMask(g, o.positions);
  EXPECT_EQ(dore::objectInCell(g, o.positions, g.cellOf(o.positions[0])), 0);
  int occupied = 0;
  for (int c = 0; c < g.cells(); ++c) {
    occupied += objects[static_cast<size_t>(c)];
    EXPECT_EQ(objects[static_cast<size_t>(c)] != 0, dore::objectInCell(g, o.positions, c) >= 0);
  }
  EXPECT_GE(occupied, 1);
  EXPECT_LE(occupied, 5);
}

// A hand-made board: an obstacle on the centre of cell 13 (row 1, column 4). Placing object 1
// is refused on that cell (2r + gap = 0.08 m) and allowed one cell away along y (0.08 m: just
// clear), and object 1 may not stay where it stands.
TEST_F(DoreGrid, PlacementMaskKeepsTheGapToOtherObjects) {
  const Observation o = env_.reset(1);
  const dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.01);
  std::vector<ObjectXY> board = {g.cellCentre(31), g.cellCentre(0), g.cellCentre(13)};
  const std::vector<char> ok = dore::placementMask(g, board, 1);
  EXPECT_FALSE(ok[13]);  // on the obstacle
  EXPECT_FALSE(ok[31]);  // on the target
  EXPECT_FALSE(ok[0]);   // where object 1 already is
  EXPECT_TRUE(ok[12]);   // 0.08 m from the obstacle: exactly 2r + gap
  EXPECT_TRUE(ok[14]);
  EXPECT_TRUE(ok[1]);  // 0.08 m from its own place: a real move
  const dore::Grid wide_gap = dore::Grid::fromObservation(o, 0.08, 0.02);
  EXPECT_FALSE(dore::placementMask(wide_gap, board, 1)[12]);
}

// An obstacle 0.03 m beside cell 13's centre (along +y) blocks the centre (2r + gap = 0.08 m).
// With place_in_cell the object goes to the cell's nearest clear point instead: on the cell's
// -y edge (0.04 m from the centre, so 0.07 m from the obstacle along y), where the 0.08 m circle
// crosses it, sqrt(0.08^2 - 0.07^2) m along x from the centre. A cell whose every point is within
// 0.08 m of an obstacle (one on cell 22's centre: the corners are 0.057 m away) has no spot.
TEST_F(DoreGrid, PlaceInCellFindsTheNearestClearPointOfABlockedCell) {
  const Observation o = env_.reset(1);
  dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.01);
  const ObjectXY centre = g.cellCentre(13);
  const std::vector<ObjectXY> board = {
      g.cellCentre(31), g.cellCentre(0), {centre.x_m, centre.y_m + 0.03}, g.cellCentre(22)};
  EXPECT_FALSE(dore::placementSpot(g, board, 1, 13).has_value());
  EXPECT_FALSE(dore::placementMask(g, board, 1)[13]);
  g.place_in_cell = true;
  const std::optional<ObjectXY> spot = dore::placementSpot(g, board, 1, 13);
  ASSERT_TRUE(spot.has_value());
  EXPECT_NEAR(std::abs(spot->x_m - centre.x_m), std::sqrt(0.08 * 0.08 - 0.07 * 0.07), 1e-6);
  EXPECT_NEAR(spot->y_m, centre.y_m - 0.04, 1e-9);
  for (const ObjectXY& b : board)
    EXPECT_GE(std::hypot(spot->x_m - b.x_m, spot->y_m - b.y_m), 0.08 - 1e-12);
  EXPECT_TRUE(dore::placementMask(g, board, 1)[13]);
  EXPECT_FALSE(dore::placementSpot(g, board, 1, 22).has_value());
  // A clear centre stays the spot.
  const ObjectXY clear = *dore::placementSpot(g, board, 1, 5);
  EXPECT_EQ(clear.x_m, g.cellCentre(5).x_m);
  EXPECT_EQ(clear.y_m, g.cellCentre(5).y_m);
}

// placementSpot searches a blocked cell against the objects near it only: on crowded N = 15 boards
// its spot is, bit for bit, the nearest clear point of the cell against every object (and none
// where that has none); a test that could pass idle is ruled out by counting the cells it moved.
TEST(DorePlaceInCell, TheNearObjectsGiveTheSpotOfTheWholeBoard) {
  Env env15(std::make_shared<const World>(testing_support::defaultScene(), 15));
  int moved = 0, full = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const Observation o = env15.reset(seed);
    dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.03);
    g.place_in_cell = true;
    const double apart = 2 * g.object_radius_m + g.placement_gap_m, half = 0.5 * g.cell_m;
    for (int cell = 0; cell < g.cells(); ++cell) {
      const ObjectXY c = g.cellCentre(cell);
      const std::optional<ObjectXY> spot = dore::placementSpot(g, o.positions, 1, cell);
      if (c.x_m > g.place_x_max_m || c.y_m > g.place_y_max_m) {
        EXPECT_FALSE(spot.has_value()) << "a cell whose centre is outside the range";
        continue;
      }
      if (spot && spot->x_m == c.x_m && spot->y_m == c.y_m) continue;  // a clear centre
      const SpotBox box{
          std::max(c.x_m - half, g.place_x_min_m), std::min(c.x_m + half, g.place_x_max_m),
          std::max(c.y_m - half, g.place_y_min_m), std::min(c.y_m + half, g.place_y_max_m)};
      const std::optional<ObjectXY> whole = nearestClearSpot(o.positions, c, apart, box);
      ASSERT_EQ(spot.has_value(), whole.has_value()) << "seed " << seed << " cell " << cell;
      if (!spot) {
        ++full;
        continue;
      }
      ++moved;
      EXPECT_EQ(spot->x_m, whole->x_m) << "seed " << seed << " cell " << cell;
      EXPECT_EQ(spot->y_m, whole->y_m) << "seed " << seed << " cell " << cell;
    }
  }
  EXPECT_GT(moved, 20);
  EXPECT_GT(full, 20);
}

// At N = 15 act relocates to spots that keep 2 r + gap to every other object (and 2 r to the moved
// one's place), some of them off their cell's centre; with place_in_cell = 0 the same boards allow
// fewer cells (an untrained agent: the rule does not depend on the weights).
TEST(DorePlaceInCell, ActPlacesClearOfEveryObjectOnACrowdedBoard) {
  Env env15(std::make_shared<const World>(testing_support::defaultScene(), 15));
  auto agent = makeDore();
  agent->initialize(15, 3);
  int relocations = 0, off_centre = 0, cells_in = 0, cells_centre = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const Observation o = env15.reset(seed);
    dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.03, 0.11);
    agent->reset(seed);
    const Action a = agent->act(o);
    const std::vector<char> centres = dore::placementMask(g, o.positions, 1);
    cells_centre += static_cast<int>(std::count(centres.begin(), centres.end(), 1));
    g.place_in_cell = true;
    const std::vector<char> mask = dore::placementMask(g, o.positions, 1);
    cells_in += static_cast<int>(std::count(mask.begin(), mask.end(), 1));
    if (a.object == 0) continue;
    ++relocations;
    const ObjectXY spot{
        o.place_x_min_m + 0.5 * (a.place[0] + 1) * (o.place_x_max_m - o.place_x_min_m),
        o.place_y_min_m + 0.5 * (a.place[1] + 1) * (o.place_y_max_m - o.place_y_min_m)};
    const ObjectXY centre = g.cellCentre(g.cellOf(spot));
    for (size_t i = 0; i < o.positions.size(); ++i) {
      const double d = std::hypot(spot.x_m - o.positions[i].x_m, spot.y_m - o.positions[i].y_m);
      const double need = static_cast<int>(i) == a.object
                              ? 2 * g.object_radius_m
                              : 2 * g.object_radius_m + g.placement_gap_m;
      EXPECT_GE(d, need - 1e-6) << "seed " << seed << " object " << i;
    }
    off_centre += std::hypot(spot.x_m - centre.x_m, spot.y_m - centre.y_m) > 1e-6;
  }
  EXPECT_GT(relocations, 3);
  EXPECT_GT(off_centre, 0);
  EXPECT_GT(cells_in, cells_centre);
}

// The target on cell 31 (row 3, column 4): with corridor_m = 0.1 the cells in front of it (rows
// 0 to 2) within 0.1 m of its line (columns 3 to 5: 0.08 m off; columns 2 and 6 are 0.16 m off)
// are refused; beside it and behind it, and everywhere with corridor_m = 0, they are not. When
// only corridor cells are free, they are allowed after all (a full board keeps its placements).
TEST_F(DoreGrid, ACorridorKeepsTheTargetsWayInFree) {
  const Observation o = env_.reset(1);
  const dore::Grid g = dore::Grid::fromObservation(o, 0.08, 0.01, 0.1);
  const std::vector<ObjectXY> board = {g.cellCentre(31), g.cellCentre(0)};
  const std::vector<char> ok = dore::placementMask(g, board, 1);
  for (int row = 0; row < 3; ++row)
    for (int col = 3; col <= 5; ++col) EXPECT_FALSE(ok[static_cast<size_t>(row * 9 + col)]);
  EXPECT_TRUE(ok[2 * 9 + 2]);  // in front, 0.16 m to the side
  EXPECT_TRUE(ok[2 * 9 + 6]);
  EXPECT_TRUE(ok[3 * 9 + 3]);  // beside the target, not in front of it
  const dore::Grid none = dore::Grid::fromObservation(o, 0.08, 0.01, 0.0);
  EXPECT_TRUE(dore::placementMask(none, board, 1)[2 * 9 + 4]);
  // A board whose only free cells lie in the corridor: they stay allowed.
  std::vector<ObjectXY> full = {g.cellCentre(31)};
  for (int cell = 0; cell < g.cells(); ++cell) {
    const bool corridor = cell / 9 < 3 && cell % 9 >= 3 && cell % 9 <= 5;
    if (!corridor && cell != 31) full.push_back(g.cellCentre(cell));
  }
  const std::vector<char> only = dore::placementMask(g, full, 1);
  EXPECT_TRUE(only[1 * 9 + 4]);
  EXPECT_EQ(std::count(only.begin(), only.end(), 1), 9);
  expectUserError([&] { dore::Grid::fromObservation(o, 0.08, 0.01, -0.1); },
                  "corridor_m must be in [0, 1) m");
}

TEST_F(DoreGrid, TheAgentRefusesWhatItCannotActOn) {
  auto agent = makeDore();
  agent->reset(1);
  const Observation o = env_.reset(3);
  expectUserError([&] { agent->act(o); }, "dore has no model");
  agent->initialize(10, 1);
  expectUserError([&] { agent->act(o); }, "the model is for N = 10");
  agent->initialize(5, 1);
  agent->setParam("place_in_cell", 2);
  expectUserError([&] { agent->act(o); }, "place_in_cell must be 0 or 1");
  agent->setParam("place_in_cell", 1);
  agent->setParam("cell_m", 0.04);
  expectUserError([&] { agent->act(o); }, "learned on a grid of cell_m = 0.08");
}

TEST_F(DoreGrid, ASavedModelActsAsItsAgentAndAFailedChoiceIsNotRepeated) {
  const std::string dir = testing_support::tempDir("dore_files");
  auto agent = makeDore();
  agent->initialize(5, 42);
  agent->save(dir + "/model.pt");
  auto loaded = makeDore();
  loaded->load(dir + "/model.pt");
  EXPECT_EQ(loaded->numObjects(), 5);
  for (uint64_t s : {1, 2, 3}) {
    const Observation o = env_.reset(s);
    agent->reset(s);
    loaded->reset(s);
    const Action a = agent->act(o), b = loaded->act(o);
    EXPECT_EQ(a.object, b.object);
    EXPECT_EQ(a.place, b.place);
    // DORE plans no base motion: the nominal pose for grasp and placement.
    EXPECT_DOUBLE_EQ(a.base[0], baseUnit(o, o.base_nominal_x_m));
    EXPECT_DOUBLE_EQ(a.base[1], baseUnit(o, o.base_nominal_x_m));
    // The same state again (the action failed): another choice, then another.
    const Action a2 = agent->act(o), a3 = agent->act(o);
    EXPECT_TRUE(a2.object != a.object || a2.place != a.place);
    EXPECT_TRUE(a3.object != a2.object || a3.place != a2.place);
    EXPECT_TRUE(a3.object != a.object || a3.place != a.place);
    agent->reset(s);
    const Action again = agent->act(o);  // a new episode forgets what failed
    EXPECT_EQ(again.object, a.object);
    EXPECT_EQ(again.place, a.place);
  }
  // Another agent's model, and a DORE model for hybrid_sac.
  std::unique_ptr<Agent> sac = AgentRegistry::instance().make("hybrid_sac");
  expectUserError([&] { sac->load(dir + "/model.pt"); }, "of agent 'dore', not of 'hybrid_sac'");
  auto fresh = makeDore();
  expectUserError([&] { fresh->load(dir + "/none.pt"); }, "no such file");
  std::string bytes = readAll(dir + "/model.pt");
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir + "/flip.pt", std::ios::binary) << bytes;
  expectUserError([&] { fresh->load(dir + "/flip.pt"); }, "flip.pt");
  EXPECT_EQ(fresh->numObjects(), 0);
}

// act runs the networks through plain copies (LibTorch's per-call overhead was most of its time);
// explore, with no exploration left, runs LibTorch's. Both choose alike at both grid sizes, before
// and after gradient steps (the copies follow the weights), and the steps did change choices.
TEST(DorePlainNetworks, ActChoosesAsLibTorchsNetworksDo) {
  Env env10(std::make_shared<const World>(testing_support::defaultScene(), 10));
  for (double cell : {0.08, 0.04}) {
    auto agent = makeDore();
    agent->setParam("cell_m", cell);
    agent->setParam("eps_start", 0);
    agent->setParam("eps_end", 0);
    agent->setParam("learning_starts", 0);
    agent->setParam("batch_size", 4);
    agent->setParam("lr", 0.05);
    agent->setParam("place_in_cell", 0);  // as training places: the cell centres
    agent->initialize(10, 9);
    // act's choice on episode `seed`'s first board, checked against explore's.
    const auto choice = [&](uint64_t seed) {
      const Observation o = env10.reset(seed);
      agent->reset(seed);
      const Action a = agent->act(o), b = agent->explore(o);
      EXPECT_EQ(a.object, b.object) << cell << " " << seed;
      EXPECT_EQ(a.place, b.place) << cell << " " << seed;
      return a;
    };
    std::vector<Action> before;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      before.push_back(choice(seed));
      agent->remember(env10.reset(seed), before.back(), seed % 2 ? -1.0 : 10.0,
                      env10.reset(seed + 50), seed % 2 == 0);
      agent->learn();
    }
    int changed = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Action a = choice(seed);
      changed += a.object != before[seed - 1].object || a.place != before[seed - 1].place;
    }
    EXPECT_GT(changed, 0) << "the updates changed no choice: the test is idle";
  }
}

// A cycle of relocations (A, B, A): with mask_revisits = 1 the choice made in A is masked when A
// comes back, with 0 it is made again; a model's file does not override the setting.
TEST_F(DoreGrid, AChoiceMadeInAStateMetBeforeIsMaskedWhenItComesBack) {
  const std::string dir = testing_support::tempDir("dore_revisits");
  auto trained = makeDore();
  trained->initialize(5, 42);
  trained->setParam("mask_revisits", 0);
  trained->save(dir + "/model.pt");
  const Observation a = env_.reset(1), b = env_.reset(2);
  ASSERT_NE(a.state, b.state);
  for (double rule : {1.0, 0.0}) {
    auto agent = makeDore();
    agent->setParam("mask_revisits", rule);
    agent->load(dir + "/model.pt");
    EXPECT_EQ(agent->param("mask_revisits"), rule);
    agent->reset(1);
    const Action first = agent->act(a);
    agent->act(b);
    const Action back = agent->act(a);
    const bool same = back.object == first.object && back.place == first.place;
    EXPECT_EQ(same, rule == 0) << "mask_revisits = " << rule;
  }
  auto agent = makeDore();
  agent->initialize(5, 1);
  agent->setParam("mask_revisits", 2);
  agent->reset(1);
  expectUserError([&] { agent->act(a); }, "mask_revisits must be 0 or 1");
}

TEST(DoreTraining, AModelOfOneNStartsARunOfAnother) {
  const std::string dir = testing_support::tempDir("dore_init_from");
  auto source = makeDore();
  source->setParam("conv_channels", 4);
  source->initialize(3, 7);
  source->save(dir + "/n03.pt");
  // The weights come from the file, whatever the run's own seed drew.
  const auto started = [&](uint64_t seed) {
    auto a = makeDore();
    a->setParam("conv_channels", 4);
    a->initialize(5, seed);
    a->startFrom(dir + "/n03.pt");
    return a;
  };
  started(1)->save(dir + "/a.pt");
  started(2)->save(dir + "/b.pt");
  auto fresh = makeDore();
  fresh->setParam("conv_channels", 4);
  fresh->initialize(5, 1);
  fresh->save(dir + "/fresh.pt");
  EXPECT_EQ(readAll(dir + "/a.pt"), readAll(dir + "/b.pt"));
  EXPECT_NE(readAll(dir + "/a.pt"), readAll(dir + "/fresh.pt"));

  auto other_grid = makeDore();
  other_grid->setParam("conv_channels", 4);
  other_grid->setParam("cell_m", 0.04);
  other_grid->initialize(5, 1);
  expectUserError([&] { other_grid->startFrom(dir + "/n03.pt"); }, "learned with cell_m = 0.08");
  auto other_width = makeDore();
  other_width->initialize(5, 1);
  expectUserError([&] { other_width->startFrom(dir + "/n03.pt"); },
                  "learned with conv_channels = 4");
  expectUserError([&] { fresh->startFrom(dir + "/none.pt"); }, "no such file");
  auto sac = testing_support::makeLearned("hybrid_sac");
  sac->initialize(3, 1);
  expectUserError([&] { sac->startFrom(dir + "/n03.pt"); }, "of agent 'dore', not of 'hybrid_sac'");
  sac->save(dir + "/sac.pt");
  expectUserError([&] { fresh->startFrom(dir + "/sac.pt"); }, "not of 'dore'");

  // Through the training loop: recorded in train_run.json; a refused model writes nothing.
  TrainOptions t;
  t.agent = "dore";
  t.num_objects = 4;
  t.steps = 30;
  t.seed = 3;
  t.out = dir + "/run";
  t.progress = false;
  t.plots = false;
  t.params = {{"conv_channels", 4}, {"batch_size", 8}, {"learning_starts", 10}};
  t.init_from = dir + "/n03.pt";
  runTraining(t);
  const std::string recorded = "\"init_from\": \"" + t.init_from + "\"";
  EXPECT_NE(readAll(dir + "/run/train_run.json").find(recorded), std::string::npos);
  // A resume needs no --init-from and keeps the record; another model is refused.
  TrainOptions more = t;
  more.resume = true;
  more.steps = 40;
  more.init_from.clear();
  runTraining(more);
  EXPECT_NE(readAll(dir + "/run/train_run.json").find(recorded), std::string::npos);
  more.steps = 50;
  more.init_from = dir + "/a.pt";
  expectUserError([&] { runTraining(more); }, "started from --init-from " + t.init_from);
  t.out = dir + "/refused";
  t.params["cell_m"] = 0.04;
  expectUserError([&] { runTraining(t); }, "learned with cell_m = 0.08");
  EXPECT_TRUE(readAll(dir + "/refused/train_log.csv").empty());
  std::ifstream none(dir + "/refused");
  EXPECT_FALSE(none.good()) << "the refused run made its folder";

  // Zero steps: the starting model for the run's N as it is, and no episode in the log.
  TrainOptions zero = t;
  zero.num_objects = 5;
  zero.steps = 0;
  zero.out = dir + "/zero";
  zero.params = {{"conv_channels", 4}};
  zero.plots = true;  // with no episode there is nothing to draw: no curves.png
  runTraining(zero);
  EXPECT_EQ(readAll(dir + "/zero/model.pt"), readAll(dir + "/a.pt"));
  const std::string log = readAll(dir + "/zero/train_log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << "the header only: " << log;
  EXPECT_FALSE(std::ifstream(dir + "/zero/curves.png").good());
  // The zero-step run's checkpoint continues it like any other: fine-tuning later is a resume.
  TrainOptions later = zero;
  later.plots = false;
  later.resume = true;
  later.init_from.clear();
  later.steps = 20;
  later.params.clear();  // a resume keeps the run's own
  const TrainSummary resumed = runTraining(later);
  EXPECT_GE(resumed.steps, 20);
  const std::string more_log = readAll(dir + "/zero/train_log.csv");
  EXPECT_EQ(std::count(more_log.begin(), more_log.end(), '\n'), 1 + resumed.episodes);
  zero.out = dir + "/zero_fresh";
  zero.init_from.clear();
  expectUserError([&] { runTraining(zero); }, "0 only with --init-from");
}

TEST(DoreTraining, TwoRunsRepeatAndAResumedRunContinuesExactly) {
  const std::string dir = testing_support::tempDir("dore_training");
  const auto options = [&](const std::string& out, int64_t steps) {
    TrainOptions t;
    t.agent = "dore";
    t.num_objects = 3;
    t.steps = steps;
    t.seed = 5;
    t.out = out;
    t.progress = false;
    t.plots = false;
    t.params = {{"conv_channels", 4},
                {"batch_size", 8},
                {"learning_starts", 40},
                {"target_update_steps", 20}};
    return t;
  };
  runTraining(options(dir + "/a", 160));
  runTraining(options(dir + "/b", 160));
  const std::string log = readAll(dir + "/a/train_log.csv");
  EXPECT_EQ(log, readAll(dir + "/b/train_log.csv"));
  // The log's alpha_c column is epsilon: 1 while the replay fills (40 steps), then falling.
  {
    std::istringstream rows(log);
    std::string line;
    std::getline(rows, line);  // the header
    double previous = 1.0;
    bool fell = false;
    while (std::getline(rows, line)) {
      std::vector<std::string> cols;
      std::stringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) cols.push_back(f);
      ASSERT_EQ(cols.size(), 10u) << line;
      const long step = std::stol(cols[1]);
      const double eps = std::stod(cols[6]);
      if (step < 40) {
        EXPECT_EQ(eps, 1.0) << line;
      }
      EXPECT_LE(eps, previous) << line;
      EXPECT_GT(eps, 0.05) << line;  // 20000 decay steps: far from eps_end after 160
      fell = fell || eps < 1.0;
      previous = eps;
    }
    EXPECT_TRUE(fell) << "epsilon never fell:\n" << log;
  }
  runTraining(options(dir + "/c", 80));
  TrainOptions more = options(dir + "/c", 160);
  more.resume = true;
  runTraining(more);
  EXPECT_EQ(readAll(dir + "/c/train_log.csv"), log);
  EXPECT_EQ(readAll(dir + "/c/model.pt"), readAll(dir + "/a/model.pt"));
  TrainOptions other = options(dir + "/c", 200);
  other.resume = true;
  other.params["cell_m"] = 0.04;
  expectUserError([&] { runTraining(other); }, "trained with cell_m = 0.08");
}

}  // namespace
}  // namespace ortamp
