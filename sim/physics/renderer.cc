#include "sim/physics/renderer.h"

#include <GL/osmesa.h>

#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/physics/mujoco_guard.h"

namespace ortamp {

struct OffscreenRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's own colour buffer (we draw into MuJoCo's FBO)
  mjvScene scene;
  mjrContext mjr;
  mjvOption option;
  std::vector<unsigned char> rgb;
};

CameraSpec defaultCamera(const SceneConfig& s, View view) {
  CameraSpec c;
  if (view == View::kFront) {
    // From behind the robot's left shoulder, high enough to see over the arm into the shelf.
    c.lookat_m = {s.shelf.front_x_m - 0.1, 0.0, s.shelf.board_top_z_m - 0.11};
    c.distance_m = 2.7;
    c.azimuth_deg = 22;
    c.elevation_deg = -30;
  } else {
    c.lookat_m = {0.5 * (s.base.x_nominal_m + s.shelf.front_x_m + s.shelf.workspace_depth_m) - 0.1,
                  0.0, s.shelf.board_top_z_m};
    c.distance_m = 2.6;
    c.azimuth_deg = 0;
    c.elevation_deg = -89.9;
    c.show_upper_board = false;
  }
  return c;
}

View parseView(const std::string& name) {
  if (name == "front") return View::kFront;
  if (name == "top") return View::kTop;
  throw UserError("unknown view '" + name + "' (expected front or top)");
}

OffscreenRenderer::OffscreenRenderer(const World& world, int width_px, int height_px)
    : world_(world), width_(width_px), height_(height_px), gl_(std::make_unique<Gl>()) {
  const mjModel* m = world.model();
  if (width_px < 1 || height_px < 1)
    throw UserError("image size must be positive, got " + std::to_string(width_px) + " x " +
                    std::to_string(height_px));
  if (width_px > m->vis.global.offwidth || height_px > m->vis.global.offheight)
    throw UserError("image " + std::to_string(width_px) + " x " + std::to_string(height_px) +
                    " is larger than the scene's offscreen buffer " +
                    std::to_string(m->vis.global.offwidth) + " x " +
                    std::to_string(m->vis.global.offheight) + " (render.offscreen_* in the scene)");
  gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!gl_->context) throw UserError("OSMesa could not create a GL context");
  gl_->buffer.resize(static_cast<size_t>(width_px) * height_px * 4);
  if (!OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width_px, height_px)) {
    OSMesaDestroyContext(gl_->context);
    throw UserError("OSMesa could not make its GL context current");
  }
  mjv_defaultScene(&gl_->scene);
  mjr_defaultContext(&gl_->mjr);
  mjv_defaultOption(&gl_->option);
  try {
    guardedMujocoCall([&] {
      mjv_makeScene(m, &gl_->scene, 2000);
      mjr_makeContext(m, &gl_->mjr, mjFONTSCALE_100);
      mjr_setBuffer(mjFB_OFFSCREEN, &gl_->mjr);
    });
  } catch (...) {
    mjv_freeScene(&gl_->scene);
    mjr_freeContext(&gl_->mjr);
    OSMesaDestroyContext(gl_->context);
    throw;
  }
  if (gl_->mjr.currentBuffer != mjFB_OFFSCREEN) {
    mjv_freeScene(&gl_->scene);
    mjr_freeContext(&gl_->mjr);
    OSMesaDestroyContext(gl_->context);
    throw UserError("MuJoCo's offscreen framebuffer is not available in this GL");
  }
  gl_->rgb.resize(static_cast<size_t>(width_px) * height_px * 3);
}

OffscreenRenderer::~OffscreenRenderer() {
  mjv_freeScene(&gl_->scene);
  mjr_freeContext(&gl_->mjr);
  OSMesaDestroyContext(gl_->context);
}

cv::Mat OffscreenRenderer::render(mjData* d, const CameraSpec& spec) {
  const mjModel* m = world_.model();
  world_.updatePoses(d);
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = spec.lookat_m[i];
  cam.distance = spec.distance_m;
  cam.azimuth = spec.azimuth_deg;
  cam.elevation = spec.elevation_deg;
  gl_->option.geomgroup[2] = spec.show_upper_board ? 1 : 0;
  const mjrRect viewport{0, 0, width_, height_};
  guardedMujocoCall([&] {
    mjv_updateScene(m, d, &gl_->option, nullptr, &cam, mjCAT_ALL, &gl_->scene);
    mjr_render(viewport, &gl_->scene, &gl_->mjr);
    mjr_readPixels(gl_->rgb.data(), nullptr, viewport, &gl_->mjr);
  });
  // GL rows run bottom-up; images top-down.
  cv::Mat rgb(height_, width_, CV_8UC3, gl_->rgb.data());
  cv::Mat bgr;
  cv::flip(rgb, bgr, 0);
  cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void writePng(const cv::Mat& image, const std::string& path) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw UserError(path + ": PNG encoding failed");
  writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace ortamp
