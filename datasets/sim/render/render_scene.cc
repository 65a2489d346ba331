#include "datasets/sim/render/render_scene.h"

#include <cmath>

namespace freedog {

std::vector<Eigen::Vector3d> RenderChessboard::Corners() const {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(static_cast<size_t>(cols * rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) corners.push_back(Corner(c, r));
  }
  return corners;
}

namespace {

bool Fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return false;
}

bool IsColor(const Eigen::Vector3d& c) {
  return c.allFinite() && c.minCoeff() >= 0.0 && c.maxCoeff() <= 255.0;
}

}  // namespace

bool RenderScene::IsValid(std::string* error) const {
  if (!IsColor(background_bgr)) return Fail(error, "background colour must be in [0, 255]");
  if (!light_direction_w.allFinite() || light_direction_w.norm() < 1e-9) {
    return Fail(error, "light direction must be a non-zero vector");
  }
  if (!(ambient >= 0.0 && ambient <= 1.0)) return Fail(error, "ambient must be in [0, 1]");
  if (ground.enabled) {
    if (!std::isfinite(ground.height) || !IsColor(ground.color_bgr)) return Fail(error, "invalid ground");
    if (!(ground.noise_amplitude >= 0.0 && ground.noise_amplitude <= 1.0) || !(ground.noise_scale > 0.0)) {
      return Fail(error, "ground noise amplitude must be in [0, 1] and scale positive");
    }
  }
  for (const RenderGroundPatch& p : patches) {
    if (p.polygon_xy.size() < 3 || !IsColor(p.color_bgr))
      return Fail(error, "a patch needs >= 3 vertices and a colour");
  }
  for (const RenderPaintedLine& l : lines) {
    if (l.points_xy.size() < 2 || !(l.width > 0.0) || !IsColor(l.color_bgr)) {
      return Fail(error, "a painted line needs >= 2 points, a positive width and a colour");
    }
  }
  for (const RenderBox& b : boxes) {
    if (!(b.size.minCoeff() > 0.0) || !IsColor(b.color_bgr) || !(b.noise_scale > 0.0) ||
        !(b.noise_amplitude >= 0.0 && b.noise_amplitude <= 1.0)) {
      return Fail(error, "a box needs positive edge lengths, a colour and a valid texture");
    }
  }
  for (const RenderChessboard& c : chessboards) {
    if (c.cols < 2 || c.rows < 2 || !(c.square_size > 0.0) || !(c.border >= 0.0) || !IsColor(c.dark_bgr) ||
        !IsColor(c.light_bgr)) {
      return Fail(error, "a chessboard needs >= 2x2 inner corners, a positive square size and colours");
    }
  }
  for (const RenderPlate& p : plates) {
    if (!(p.width > 0.0) || !(p.height > 0.0) || !IsColor(p.color_bgr)) {
      return Fail(error, "a plate needs a positive size and a colour");
    }
    for (const RenderPaintedRect& r : p.rects) {
      if (!r.min_xy.allFinite() || !r.max_xy.allFinite() || !(r.max_xy.x() > r.min_xy.x()) ||
          !(r.max_xy.y() > r.min_xy.y()) || !IsColor(r.color_bgr)) {
        return Fail(error, "a painted rectangle needs min < max and a colour");
      }
    }
  }
  return true;
}

}  // namespace freedog
