// Headless rendering of a World state through OSMesa (software GL: no display, no GPU).
//
// Thread rules: a GL context belongs to the thread that made it current. Create, use and destroy
// an OffscreenRenderer on one thread; make one per thread if you render from several.
#pragma once

#include <array>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "sim/physics/world.h"

namespace ortamp {

enum class View { kFront, kTop };

struct CameraSpec {
  std::array<double, 3> lookat_m{0, 0, 0};
  double distance_m = 2.0;
  double azimuth_deg = 0;
  double elevation_deg = -30;
  bool show_upper_board = true;  // the top view hides it to see the objects
};

// The camera of a named view for this scene: front (behind and above the robot, looking into the
// shelf, like the paper's Fig. 6) or top (straight down on the board).
CameraSpec defaultCamera(const SceneConfig& scene, View view);
View parseView(const std::string& name);  // "front" | "top"; throws UserError otherwise

class OffscreenRenderer {
 public:
  // Throws UserError if the size exceeds the model's offscreen buffer or GL cannot start.
  OffscreenRenderer(const World& world, int width_px, int height_px);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders the state in d (World::updatePoses is applied first) into a BGR image, top row first.
  cv::Mat render(mjData* d, const CameraSpec& camera);

 private:
  struct Gl;
  const World& world_;
  int width_, height_;
  std::unique_ptr<Gl> gl_;
};

// Writes a PNG with OpenCV (atomically: temp file, then rename). Throws UserError on failure.
void writePng(const cv::Mat& image, const std::string& path);

}  // namespace ortamp
