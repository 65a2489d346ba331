#include "datasets/sim/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/core/utility.hpp>

namespace freedog {

bool CameraRendererOptions::IsValid(std::string* error) const {
  if (image_width < 1 || image_height < 1) {
    if (error) *error = "CameraRendererOptions: image size must be positive";
    return false;
  }
  if (supersampling < 1 || supersampling > 16) {
    if (error) *error = "CameraRendererOptions.supersampling must be in [1, 16]";
    return false;
  }
  return true;
}

bool PhotometricOptions::IsValid(std::string* error) const {
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    if (error) *error = "PhotometricOptions.gain must be positive";
    return false;
  }
  if (!white_balance_bgr.allFinite() || !(white_balance_bgr.minCoeff() > 0.0)) {
    if (error) *error = "PhotometricOptions.white_balance_bgr must be positive";
    return false;
  }
  if (!(noise_sigma >= 0.0) || !std::isfinite(noise_sigma)) {
    if (error) *error = "PhotometricOptions.noise_sigma must be non-negative";
    return false;
  }
  if (!(gamma > 0.0) || !std::isfinite(gamma)) {
    if (error) *error = "PhotometricOptions.gamma must be positive";
    return false;
  }
  return true;
}

namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();
// Hits closer than this along the ray are ignored (the ray starts at the optical centre).
constexpr double kMinRayDistance = 1e-6;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Value in [-1, 1] at an integer lattice point.
double LatticeValue(int64_t ix, int64_t iy, uint64_t seed) {
  const uint64_t h = SplitMix64(seed ^ SplitMix64(static_cast<uint64_t>(ix) * 0x9E3779B1ull ^
                                                  SplitMix64(static_cast<uint64_t>(iy))));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

// Smooth value noise in [-1, 1]: lattice values blended with a C1 smoothstep.
double ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
  const double a = LatticeValue(ix, iy, seed), b = LatticeValue(ix + 1, iy, seed);
  const double c = LatticeValue(ix, iy + 1, seed), d = LatticeValue(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) * (1.0 - sy) + (c + (d - c) * sx) * sy;
}

// Two octaves (coarse at `scale`, fine at scale / 4), in [-1, 1].
double Texture(double u, double v, double scale, uint64_t seed) {
  return 0.7 * ValueNoise(u / scale, v / scale, seed) + 0.3 * ValueNoise(4.0 * u / scale, 4.0 * v / scale, seed + 1);
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, double x, double y) {
  // Even-odd rule (crossing number), either winding.
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

double DistanceToPolyline(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& p) {
  double best = kNoHit;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Eigen::Vector2d ab = points[i + 1] - points[i];
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p - points[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (points[i] + s * ab - p).norm());
  }
  return best;
}

// An object's pose resolved for one frame: rays are intersected in the object's own frame,
// so each object keeps R_o_w and the camera centre in its frame.
struct PreparedObject {
  Eigen::Matrix3d R_o_w;
  Eigen::Vector3d p_o_c;  // camera centre in the object frame
  Eigen::Matrix3d R_w_o;
};

class FrameTracer {
 public:
  FrameTracer(const RenderScene& scene, const Rigid3d& T_w_c) : scene_(scene) {
    R_w_c_ = T_w_c.Rotation();
    p_w_c_ = T_w_c.t;
    light_w_ = scene.light_direction_w.normalized();
    for (const RenderChessboard& b : scene.chessboards) boards_.push_back(Prepare(b.T_w_board));
    for (const RenderBox& b : scene.boxes) boxes_.push_back(Prepare(b.T_w_box));
    for (const RenderPlate& p : scene.plates) plates_.push_back(Prepare(p.T_w_plate));
    for (const RenderChessboard& b : scene.chessboards) {
      const double margin = b.square_size + b.border;
      board_min_.emplace_back(-margin, -margin);
      board_max_.emplace_back((b.cols - 1) * b.square_size + margin, (b.rows - 1) * b.square_size + margin);
    }
  }

  // Colour seen along the ray (x', y', 1) in C.
  Eigen::Vector3d Trace(const Eigen::Vector3f& ray_c) const {
    if (ray_c.z() == 0.0f) return scene_.background_bgr;
    const Eigen::Vector3d d_w = R_w_c_ * ray_c.cast<double>();
    double best_t = kNoHit;
    Eigen::Vector3d color = scene_.background_bgr;
    Eigen::Vector3d normal_w = Eigen::Vector3d::UnitZ();

    if (scene_.ground.enabled && std::abs(d_w.z()) > 1e-15) {
      const double t = (scene_.ground.height - p_w_c_.z()) / d_w.z();
      if (t > kMinRayDistance) {
        best_t = t;
        const Eigen::Vector3d p = p_w_c_ + t * d_w;
        color = GroundColor(p.x(), p.y());
        normal_w = Eigen::Vector3d::UnitZ();
      }
    }
    for (size_t i = 0; i < boards_.size(); ++i) {
      const PreparedObject& o = boards_[i];
      const Eigen::Vector3d d = o.R_o_w * d_w;
      if (std::abs(d.z()) < 1e-15) continue;
      const double t = -o.p_o_c.z() / d.z();
      if (!(t > kMinRayDistance && t < best_t)) continue;
      const double x = o.p_o_c.x() + t * d.x(), y = o.p_o_c.y() + t * d.y();
      if (x < board_min_[i].x() || y < board_min_[i].y() || x > board_max_[i].x() || y > board_max_[i].y()) continue;
      best_t = t;
      color = BoardColor(scene_.chessboards[i], x, y);
      normal_w = o.R_w_o.col(2);
    }
    for (size_t i = 0; i < boxes_.size(); ++i) {
      const PreparedObject& o = boxes_[i];
      const RenderBox& box = scene_.boxes[i];
      const Eigen::Vector3d d = o.R_o_w * d_w;
      const Eigen::Vector3d half = 0.5 * box.size;
      // Slab method: the entry distance is the largest of the per-axis entries.
      double t_enter = -kNoHit, t_exit = kNoHit;
      int axis = -1;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (std::abs(d(k)) < 1e-15) {
          if (std::abs(o.p_o_c(k)) > half(k)) miss = true;
          continue;
        }
        double t0 = (-half(k) - o.p_o_c(k)) / d(k), t1 = (half(k) - o.p_o_c(k)) / d(k);
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > t_enter) {
          t_enter = t0;
          axis = k;
        }
        t_exit = std::min(t_exit, t1);
        if (t_enter > t_exit) miss = true;
      }
      if (miss || axis < 0 || !(t_enter > kMinRayDistance && t_enter < best_t)) continue;
      best_t = t_enter;
      const Eigen::Vector3d p = o.p_o_c + t_enter * d;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const uint64_t face = static_cast<uint64_t>(i) * 6 + static_cast<uint64_t>(axis) * 2 + (d(axis) > 0 ? 1 : 0);
      const double n = box.noise_amplitude == 0.0 ? 0.0 : Texture(p(a), p(b), box.noise_scale, SplitMix64(face));
      color = box.color_bgr * (1.0 + box.noise_amplitude * n);
      normal_w = o.R_w_o.col(axis);
    }
    for (size_t i = 0; i < plates_.size(); ++i) {
      const PreparedObject& o = plates_[i];
      const RenderPlate& plate = scene_.plates[i];
      const Eigen::Vector3d d = o.R_o_w * d_w;
      if (std::abs(d.z()) < 1e-15) continue;
      const double t = -o.p_o_c.z() / d.z();
      if (!(t > kMinRayDistance && t < best_t)) continue;
      const double x = o.p_o_c.x() + t * d.x(), y = o.p_o_c.y() + t * d.y();
      if (std::abs(x) > 0.5 * plate.width || std::abs(y) > 0.5 * plate.height) continue;
      best_t = t;
      color = plate.color_bgr;
      for (auto it = plate.rects.rbegin(); it != plate.rects.rend(); ++it) {
        if (x >= it->min_xy.x() && x < it->max_xy.x() && y >= it->min_xy.y() && y < it->max_xy.y()) {
          color = it->color_bgr;
          break;
        }
      }
      normal_w = o.R_w_o.col(2);
    }
    if (best_t == kNoHit) return color;
    // Lambertian shading with the normal turned towards the camera.
    if (normal_w.dot(d_w) > 0.0) normal_w = -normal_w;
    const double shade = scene_.ambient + (1.0 - scene_.ambient) * std::max(0.0, normal_w.dot(light_w_));
    return color * shade;
  }

 private:
  PreparedObject Prepare(const Rigid3d& T_w_o) const {
    PreparedObject o;
    o.R_w_o = T_w_o.Rotation();
    o.R_o_w = o.R_w_o.transpose();
    o.p_o_c = o.R_o_w * (p_w_c_ - T_w_o.t);
    return o;
  }

  Eigen::Vector3d GroundColor(double x, double y) const {
    // Painted lines are drawn over patches, patches over the textured ground; later
    // entries over earlier ones.
    for (auto it = scene_.lines.rbegin(); it != scene_.lines.rend(); ++it) {
      if (DistanceToPolyline(it->points_xy, Eigen::Vector2d(x, y)) <= 0.5 * it->width) return it->color_bgr;
    }
    for (auto it = scene_.patches.rbegin(); it != scene_.patches.rend(); ++it) {
      if (InsidePolygon(it->polygon_xy, x, y)) return it->color_bgr;
    }
    const RenderGround& g = scene_.ground;
    if (g.noise_amplitude == 0.0) return g.color_bgr;
    return g.color_bgr * (1.0 + g.noise_amplitude * Texture(x, y, g.noise_scale, g.noise_seed));
  }

  static Eigen::Vector3d BoardColor(const RenderChessboard& b, double x, double y) {
    const double s = b.square_size;
    // Squares span [-s, cols s] x [-s, rows s]; the rest of the board is the white border.
    if (x < -s || y < -s || x > b.cols * s || y > b.rows * s) return b.light_bgr;
    const int i = std::min(b.cols, static_cast<int>(std::floor(x / s)) + 1);
    const int j = std::min(b.rows, static_cast<int>(std::floor(y / s)) + 1);
    return (i + j) % 2 == 0 ? b.dark_bgr : b.light_bgr;
  }

  const RenderScene& scene_;
  Eigen::Matrix3d R_w_c_;
  Eigen::Vector3d p_w_c_;
  Eigen::Vector3d light_w_;
  std::vector<PreparedObject> boards_;
  std::vector<PreparedObject> boxes_;
  std::vector<PreparedObject> plates_;
  std::vector<Eigen::Vector2d> board_min_, board_max_;
};

}  // namespace

CameraRenderer::CameraRenderer(const PinholeRadtand& camera, const CameraRendererOptions& options)
    : camera_(camera), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!IsValid(camera, &error)) throw std::invalid_argument("CameraRenderer: " + error);
  const int w = options.image_width, h = options.image_height, s = options.supersampling;
  const int per_pixel = s * s;
  rays_c_.resize(static_cast<size_t>(w) * h * per_pixel);
  std::vector<int> invalid_per_row(h, 0);
  // Subsample offsets on a regular grid centred on the pixel centre (integer coordinates).
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      for (int u = 0; u < w; ++u) {
        Eigen::Vector3f* out = &rays_c_[(static_cast<size_t>(v) * w + u) * per_pixel];
        for (int sy = 0; sy < s; ++sy) {
          for (int sx = 0; sx < s; ++sx) {
            const Eigen::Vector2d pixel(u + (sx + 0.5) / s - 0.5, v + (sy + 0.5) / s - 0.5);
            Eigen::Vector3d ray;
            if (Unproject(camera_, pixel, &ray)) {
              out[sy * s + sx] = ray.cast<float>();
            } else {
              out[sy * s + sx] = Eigen::Vector3f::Zero();
              ++invalid_per_row[v];
            }
          }
        }
      }
    }
  });
  for (int n : invalid_per_row) num_invalid_ += n;
}

cv::Mat CameraRenderer::RenderLinear(const RenderScene& scene, const Rigid3d& T_w_c) const {
  std::string error;
  if (!scene.IsValid(&error)) throw std::invalid_argument("RenderScene: " + error);
  const int w = options_.image_width, h = options_.image_height;
  const int per_pixel = options_.supersampling * options_.supersampling;
  const FrameTracer tracer(scene, T_w_c);
  cv::Mat image(h, w, CV_32FC3);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      cv::Vec3f* row = image.ptr<cv::Vec3f>(v);
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3f* rays = &rays_c_[(static_cast<size_t>(v) * w + u) * per_pixel];
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int k = 0; k < per_pixel; ++k) sum += tracer.Trace(rays[k]);
        sum /= per_pixel;
        row[u] = cv::Vec3f(static_cast<float>(sum(0)), static_cast<float>(sum(1)), static_cast<float>(sum(2)));
      }
    }
  });
  return image;
}

cv::Mat ApplyPhotometricEffects(const cv::Mat& linear_bgr, const PhotometricOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (linear_bgr.type() != CV_32FC3) throw std::invalid_argument("ApplyPhotometricEffects: expected CV_32FC3");
  cv::Mat image = linear_bgr.mul(cv::Scalar(options.gain * options.white_balance_bgr(0),
                                            options.gain * options.white_balance_bgr(1),
                                            options.gain * options.white_balance_bgr(2)));
  if (options.noise_sigma > 0.0) {
    cv::Mat noise(image.size(), CV_32FC3);
    // cv::RNG with state 0 is degenerate (OpenCV replaces it by a fixed constant), so seed 0
    // is mapped to another fixed value explicitly.
    cv::RNG rng(options.noise_seed == 0 ? 0x5eed5eedull : options.noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(options.noise_sigma));
    image += noise;
  }
  cv::min(cv::max(image, 0.0), 255.0, image);
  if (options.gamma != 1.0) {
    image *= 1.0 / 255.0;
    cv::pow(image, 1.0 / options.gamma, image);
    image *= 255.0;
  }
  cv::Mat out;
  image.convertTo(out, CV_8UC3);  // rounds to nearest and saturates
  return out;
}

cv::Mat CameraRenderer::Render(const RenderScene& scene, const Rigid3d& T_w_c,
                               const PhotometricOptions& photometric) const {
  std::string error;
  if (!photometric.IsValid(&error)) throw std::invalid_argument(error);
  return ApplyPhotometricEffects(RenderLinear(scene, T_w_c), photometric);
}

}  // namespace freedog
