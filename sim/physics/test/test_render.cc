// Headless rendering through OSMesa: the images show what the scene holds.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "sim/common/errors.h"
#include "sim/physics/renderer.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

// Pixels whose dominant channel is the one of the object's colour (shading changes brightness,
// not which channel dominates): red for the target, blue for the obstacles.
int countDominant(const cv::Mat& bgr, int channel) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int c = p[channel], o1 = p[(channel + 1) % 3], o2 = p[(channel + 2) % 3];
      if (c > 60 && c > 1.6 * o1 && c > 1.6 * o2) ++n;
    }
  return n;
}
constexpr int kRed = 2, kBlue = 0;

TEST(Render, TopViewShowsTheTargetAndObstaclesAndMovesWithThem) {
  const SceneConfig scene = defaultScene();
  World world(scene, 5);
  MjDataPtr d = world.makeData();
  const Instance inst = generateInstance(scene, 5, 3);
  world.setObjects(d.get(), inst.objects);
  OffscreenRenderer renderer(world, 640, 480);
  const cv::Mat top = renderer.render(d.get(), defaultCamera(scene, View::kTop));
  ASSERT_EQ(top.rows, 480);
  ASSERT_EQ(top.cols, 640);
  const int target = countDominant(top, kRed);
  const int obstacles = countDominant(top, kBlue);
  EXPECT_GT(target, 30) << "the target is visible from above";
  EXPECT_GT(obstacles, 4 * 30) << "four obstacles are visible";

  // Moving the target out of view (below the floor) removes its pixels: the image is live.
  {
    const mjModel* m = world.model();
    const int j = m->body_jntadr[world.bodyId("object_0")];
    d->qpos[m->jnt_qposadr[j] + 2] = -5.0;  // object_0's free joint: below the floor
  }
  const cv::Mat gone = renderer.render(d.get(), defaultCamera(scene, View::kTop));
  EXPECT_LT(countDominant(gone, kRed), target / 10);
}

TEST(Render, FrontViewIsNotBlankAndWritesAPng) {
  const SceneConfig scene = defaultScene();
  World world(scene, 10);
  MjDataPtr d = world.makeData();
  world.setObjects(d.get(), generateInstance(scene, 10, 3).objects);
  OffscreenRenderer renderer(world, 640, 480);
  const cv::Mat img = renderer.render(d.get(), defaultCamera(scene, View::kFront));
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "a textured scene, not a flat colour";
  const std::string path = testing_support::tempDir("render") + "/front.png";
  writePng(img, path);
  const cv::Mat back = cv::imread(path);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0) << "PNG is lossless";
}

TEST(Render, TooLargeAnImageIsAUserError) {
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  EXPECT_THROW(OffscreenRenderer(world, scene.render.offscreen_width_px + 1, 100), UserError);
  EXPECT_THROW(OffscreenRenderer(world, 0, 100), UserError);
  EXPECT_THROW(parseView("side"), UserError);
}

}  // namespace
}  // namespace ortamp
