#include "bench/snapshot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace ortamp {

bool projectToImage(const CameraSpec& c, double fovy_deg, cv::Size size,
                    const std::array<double, 3>& p, cv::Point2d* pixel) {
  // MuJoCo's free camera (mjv_updateCamera): forward from azimuth and elevation, up orthogonal
  // to it in the vertical plane, the eye `distance` behind the look-at point.
  const double az = c.azimuth_deg * M_PI / 180, el = c.elevation_deg * M_PI / 180;
  const double fwd[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double up[3] = {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
  const double right[3] = {fwd[1] * up[2] - fwd[2] * up[1], fwd[2] * up[0] - fwd[0] * up[2],
                           fwd[0] * up[1] - fwd[1] * up[0]};
  double rel[3];
  for (int i = 0; i < 3; ++i) rel[i] = p[i] - (c.lookat_m[i] - c.distance_m * fwd[i]);
  const auto dot = [&](const double* a) { return a[0] * rel[0] + a[1] * rel[1] + a[2] * rel[2]; };
  const double z = dot(fwd);
  if (z <= 1e-9) return false;
  // mjr_render: the frustum's half-height is tan(fovy / 2), its half-width that times the aspect.
  const double f = 0.5 * size.height / std::tan(0.5 * fovy_deg * M_PI / 180);
  pixel->x = 0.5 * size.width + f * dot(right) / z;
  pixel->y = 0.5 * size.height - f * dot(up) / z;
  return true;
}

std::vector<std::string> wrapText(const std::string& text, double scale, int width_px) {
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  int baseline = 0;
  while (words >> word) {
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() &&
        cv::getTextSize(longer, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width > width_px) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

int drawCaption(cv::Mat& img, const std::string& text) {
  const int h = std::max(14, img.rows / 26);  // line height
  const double scale = h / 30.0;
  const std::vector<std::string> lines = wrapText(text, scale, img.cols - 12);
  const int band = std::min(img.rows, static_cast<int>(lines.size()) * (h + 4) + 8);
  cv::rectangle(img, {0, 0}, {img.cols, band}, cv::Scalar(255, 255, 255), cv::FILLED);
  for (size_t i = 0; i < lines.size(); ++i)
    cv::putText(img, lines[i], {6, static_cast<int>(i + 1) * (h + 4)}, cv::FONT_HERSHEY_SIMPLEX,
                scale, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  return band;
}

void markObject(cv::Mat& img, cv::Point2d c, double r) {
  const int thick = std::max(2, img.rows / 160);
  cv::circle(img, c, static_cast<int>(std::lround(r * 1.45)), cv::Scalar(0, 215, 255), thick,
             cv::LINE_AA);  // amber (BGR)
}

void markSpot(cv::Mat& img, cv::Point2d c, double r) {
  const int thick = std::max(2, img.rows / 200);
  const cv::Scalar magenta(200, 0, 220);
  cv::circle(img, c, static_cast<int>(std::lround(r)), magenta, thick, cv::LINE_AA);
  const double d = 0.7 * r;
  cv::line(img, c + cv::Point2d(-d, -d), c + cv::Point2d(d, d), magenta, thick, cv::LINE_AA);
  cv::line(img, c + cv::Point2d(-d, d), c + cv::Point2d(d, -d), magenta, thick, cv::LINE_AA);
}

}  // namespace ortamp
