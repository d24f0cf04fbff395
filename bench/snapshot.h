// Drawing on rendered frames, for render-episode's snapshots: where a world point lands in the
// image of a camera, a ring around the object an action chose, a mark on its relocation spot, and
// captions wrapped to the frame's width.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/physics/renderer.h"

namespace ortamp {

// The pixel (x right, y down) where world point p appears in a `size` image of MuJoCo's free
// camera `camera` with vertical field of view `fovy_deg` (the model's vis.global.fovy). Returns
// false when p is behind the camera.
bool projectToImage(const CameraSpec& camera, double fovy_deg, cv::Size size,
                    const std::array<double, 3>& p, cv::Point2d* pixel);

// Lines of `text` broken at spaces so that each fits `width_px` in OpenCV's Hershey simplex font
// at `scale` (a word longer than the width gets a line of its own).
std::vector<std::string> wrapText(const std::string& text, double scale, int width_px);

// A white band at the top of the image holding the wrapped caption; returns the band's height.
int drawCaption(cv::Mat& image, const std::string& text);

// A ring around an object (the chosen one) and a cross in a ring on a spot (where it goes).
void markObject(cv::Mat& image, cv::Point2d centre, double radius_px);
void markSpot(cv::Mat& image, cv::Point2d centre, double radius_px);

}  // namespace ortamp
