// The ray caster of CameraRenderer (camera_renderer.h). About 600 lines on purpose: the
// per-ray tracer, the ground's texture lattice and the scene intersections stay in one
// translation unit so that the compiler inlines the per-ray path (a 640x480 frame is 307k
// rays, 11 ms); the per-frame sensor effects are in photometric_effects.cc.
#include "datasets/sim/render/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <opencv2/core/utility.hpp>

#include "datasets/random_stream.h"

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

namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();
// Hits closer than this along the ray are ignored (the ray starts at the optical centre).
constexpr double kMinRayDistance = 1e-6;

// Value in [-1, 1] at an integer lattice point.
double LatticeValue(int64_t ix, int64_t iy, uint64_t seed) {
  const uint64_t h = SplitMix64(
      seed ^ SplitMix64(static_cast<uint64_t>(ix) * 0x9E3779B1ull ^ SplitMix64(static_cast<uint64_t>(iy))));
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
  return 0.7 * ValueNoise(u / scale, v / scale, seed) +
         0.3 * ValueNoise(4.0 * u / scale, 4.0 * v / scale, seed + 1);
}

// Lattice values of one noise octave on an n x n window of lattice points, so that the
// texture of the ground around the camera costs four table reads per octave instead of four
// hashes; points outside the window are hashed as before (same values either way).
// std::floor for |x| < 2^63 without a library call.
inline double Floor(double x) {
  if (!(std::abs(x) < 9.0e18)) return std::floor(x);
  const double t = static_cast<double>(static_cast<int64_t>(x));
  return t > x ? t - 1.0 : t;
}

struct LatticeWindow {
  uint64_t seed = 0;
  int64_t ix0 = 0, iy0 = 0;
  int n = 0;
  std::vector<double> values;  // row-major (iy - iy0, ix - ix0)

  void Build(uint64_t s, int64_t cx, int64_t cy, int size) {
    seed = s;
    n = size;
    ix0 = cx - size / 2;
    iy0 = cy - size / 2;
    values.resize(static_cast<size_t>(n) * n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i)
        values[static_cast<size_t>(j) * n + i] = LatticeValue(ix0 + i, iy0 + j, seed);
    }
  }
  __attribute__((noinline)) void Corners(int64_t ix, int64_t iy, double* a, double* b, double* c,
                                         double* d) const {
    *a = LatticeValue(ix, iy, seed);
    *b = LatticeValue(ix + 1, iy, seed);
    *c = LatticeValue(ix, iy + 1, seed);
    *d = LatticeValue(ix + 1, iy + 1, seed);
  }
  // Whether (cx, cy) lies in the central half of the window.
  bool Centred(int64_t cx, int64_t cy) const {
    const int64_t rx = cx - ix0, ry = cy - iy0;
    return n > 0 && rx >= n / 4 && ry >= n / 4 && rx < n - n / 4 && ry < n - n / 4;
  }
  // ValueNoise(x, y, seed).
  __attribute__((always_inline)) double Noise(double x, double y) const {
    const double fx = Floor(x), fy = Floor(y);
    const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
    const double tx = x - fx, ty = y - fy;
    const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
    const int64_t rx = ix - ix0, ry = iy - iy0;
    double a, b, c, d;
    if (rx >= 0 && ry >= 0 && rx + 1 < n && ry + 1 < n) {
      const double* v = &values[static_cast<size_t>(ry) * n + static_cast<size_t>(rx)];
      a = v[0];
      b = v[1];
      c = v[n];
      d = v[n + 1];
    } else {
      Corners(ix, iy, &a, &b, &c, &d);
    }
    return (a + (b - a) * sx) * (1.0 - sy) + (c + (d - c) * sx) * sy;
  }
};

// The ground texture's two octaves (Texture()) tabulated around a camera position.
struct GroundNoise {
  double scale = 0.0;
  uint64_t seed = 0;
  LatticeWindow coarse, fine;

  // Lattice points per side: the coarse window spans +-80 wavelengths (+-6.4 m at 8 cm).
  static constexpr int kCoarseSize = 160;
  static constexpr int kFineSize = 4 * kCoarseSize;

  bool Fits(const RenderGround& g, const Eigen::Vector3d& p_w_c) const {
    return scale == g.noise_scale && seed == g.noise_seed &&
           coarse.Centred(static_cast<int64_t>(std::floor(p_w_c.x() / scale)),
                          static_cast<int64_t>(std::floor(p_w_c.y() / scale))) &&
           fine.Centred(static_cast<int64_t>(std::floor(4.0 * p_w_c.x() / scale)),
                        static_cast<int64_t>(std::floor(4.0 * p_w_c.y() / scale)));
  }
  void Build(const RenderGround& g, const Eigen::Vector3d& p_w_c) {
    scale = g.noise_scale;
    seed = g.noise_seed;
    coarse.Build(seed, static_cast<int64_t>(std::floor(p_w_c.x() / scale)),
                 static_cast<int64_t>(std::floor(p_w_c.y() / scale)), kCoarseSize);
    fine.Build(seed + 1, static_cast<int64_t>(std::floor(4.0 * p_w_c.x() / scale)),
               static_cast<int64_t>(std::floor(4.0 * p_w_c.y() / scale)), kFineSize);
  }
  // Texture(u, v, scale, seed).
  double Texture(double u, double v) const {
    // 4 u / scale == 4 (u / scale) exactly (scaling by a power of two).
    const double x = u / scale, y = v / scale;
    return 0.7 * coarse.Noise(x, y) + 0.3 * fine.Noise(4.0 * x, 4.0 * y);
  }
};

// A uniform grid over the ground plane listing, per cell, the items whose bounding box
// overlaps the cell, in insertion order.
class GroundGrid {
 public:
  struct Box {
    Eigen::Vector2d min, max;
    int item;
  };

  void Build(const std::vector<Box>& boxes) {
    if (boxes.empty()) return;
    Eigen::Vector2d lo = boxes[0].min, hi = boxes[0].max;
    for (const Box& b : boxes) {
      lo = lo.cwiseMin(b.min);
      hi = hi.cwiseMax(b.max);
    }
    const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    if (!std::isfinite(extent)) return;
    x0_ = lo.x();
    y0_ = lo.y();
    inv_cell_ = extent > 0.0 ? kMaxCells / extent : 1.0;
    nx_ = std::min(kMaxCells, CellX(hi.x())) + 1;
    ny_ = std::min(kMaxCells, CellY(hi.y())) + 1;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    auto for_cells = [&](const Box& b, auto&& f) {
      const int i1 = std::min(nx_ - 1, CellX(b.max.x())), j1 = std::min(ny_ - 1, CellY(b.max.y()));
      for (int j = CellY(b.min.y()); j <= j1; ++j) {
        for (int i = CellX(b.min.x()); i <= i1; ++i) f(j * nx_ + i);
      }
    };
    for (const Box& b : boxes) for_cells(b, [&](int c) { ++start_[c + 1]; });
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(start_.back());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (const Box& b : boxes) for_cells(b, [&](int c) { items_[fill[c]++] = b.item; });
  }

  // The items whose box may contain (x, y): [*begin, *end).
  bool Lookup(double x, double y, const int** begin, const int** end) const {
    if (nx_ == 0 || !(x >= x0_) || !(y >= y0_)) return false;
    const double fx = (x - x0_) * inv_cell_, fy = (y - y0_) * inv_cell_;
    if (!(fx < nx_) || !(fy < ny_)) return false;
    const int c = static_cast<int>(fy) * nx_ + static_cast<int>(fx);
    if (start_[c] == start_[c + 1]) return false;
    *begin = items_.data() + start_[c];
    *end = items_.data() + start_[c + 1];
    return true;
  }

 private:
  static constexpr int kMaxCells = 128;
  int CellX(double x) const { return std::max(0, static_cast<int>(std::floor((x - x0_) * inv_cell_))); }
  int CellY(double y) const { return std::max(0, static_cast<int>(std::floor((y - y0_) * inv_cell_))); }

  double x0_ = 0.0, y0_ = 0.0, inv_cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, items_;
};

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

// An object's pose resolved for one frame: rays are intersected in the object's own frame,
// so each object keeps R_o_w and the camera centre in its frame.
struct PreparedObject {
  Eigen::Matrix3d R_o_w;
  Eigen::Vector3d p_o_c;  // camera centre in the object frame
  Eigen::Matrix3d R_w_o;
};

class FrameTracer {
 public:
  FrameTracer(const RenderScene& scene, const Rigid3d& T_w_c, const GroundNoise* ground_noise)
      : scene_(scene), ground_noise_(ground_noise) {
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
    BuildLineGrid();
    BuildPatchGrid();
    ground_only_ =
        scene.ground.enabled && scene.chessboards.empty() && scene.boxes.empty() && scene.plates.empty();
    ground_shade_up_ = Lambert(Eigen::Vector3d::UnitZ());
    ground_shade_down_ = Lambert(-Eigen::Vector3d::UnitZ());
  }

  // Colour seen along the ray (x', y', 1) in C: the nearest hit over the ground, the
  // chessboards, the boxes and the plates, in that order (a later object replaces a hit only
  // when strictly nearer), shaded by its face's normal.
  Eigen::Vector3d Trace(const Eigen::Vector3f& ray_c) const {
    if (ray_c.z() == 0.0f) return scene_.background_bgr;
    const Eigen::Vector3d d_w = R_w_c_ * ray_c.cast<double>();
    if (ground_only_) return TraceGroundOnly(d_w);
    Hit hit{kNoHit, scene_.background_bgr, Eigen::Vector3d::UnitZ()};
    HitGround(d_w, &hit);
    HitChessboards(d_w, &hit);
    HitBoxes(d_w, &hit);
    HitPlates(d_w, &hit);
    if (hit.t == kNoHit) return hit.color;
    // Lambertian shading with the normal turned towards the camera.
    if (hit.normal_w.dot(d_w) > 0.0) hit.normal_w = -hit.normal_w;
    return hit.color * Lambert(hit.normal_w);
  }

 private:
  // The nearest surface found so far along a ray: distance, unshaded colour, normal in W.
  struct Hit {
    double t;
    Eigen::Vector3d color;
    Eigen::Vector3d normal_w;
  };

  // Shade of a face with normal n (turned towards the camera): ambient plus the diffuse share.
  double Lambert(const Eigen::Vector3d& n) const {
    return scene_.ambient + (1.0 - scene_.ambient) * std::max(0.0, n.dot(light_w_));
  }

  // Only the ground plane: the same computation as Trace without the object loops, with the
  // shading of its two sides precomputed.
  Eigen::Vector3d TraceGroundOnly(const Eigen::Vector3d& d_w) const {
    if (!(std::abs(d_w.z()) > 1e-15)) return scene_.background_bgr;
    const double t = (scene_.ground.height - p_w_c_.z()) / d_w.z();
    if (!(t > kMinRayDistance)) return scene_.background_bgr;
    const Eigen::Vector3d p = p_w_c_ + t * d_w;
    return GroundColor(p.x(), p.y()) * (d_w.z() > 0.0 ? ground_shade_down_ : ground_shade_up_);
  }

  // The terrain board (§5.3): the ground plane z = ground.height, seen from either side.
  void HitGround(const Eigen::Vector3d& d_w, Hit* hit) const {
    if (!scene_.ground.enabled || !(std::abs(d_w.z()) > 1e-15)) return;
    const double t = (scene_.ground.height - p_w_c_.z()) / d_w.z();
    if (!(t > kMinRayDistance)) return;
    hit->t = t;
    const Eigen::Vector3d p = p_w_c_ + t * d_w;
    hit->color = GroundColor(p.x(), p.y());
    hit->normal_w = Eigen::Vector3d::UnitZ();
  }

  // Chessboard rigs (§5.2.2): the board plane z = 0 of each board frame, within the board's
  // white border.
  void HitChessboards(const Eigen::Vector3d& d_w, Hit* hit) const {
    for (size_t i = 0; i < boards_.size(); ++i) {
      const PreparedObject& o = boards_[i];
      const Eigen::Vector3d d = o.R_o_w * d_w;
      if (std::abs(d.z()) < 1e-15) continue;
      const double t = -o.p_o_c.z() / d.z();
      if (!(t > kMinRayDistance && t < hit->t)) continue;
      const double x = o.p_o_c.x() + t * d.x(), y = o.p_o_c.y() + t * d.y();
      if (x < board_min_[i].x() || y < board_min_[i].y() || x > board_max_[i].x() || y > board_max_[i].y())
        continue;
      hit->t = t;
      hit->color = BoardColor(scene_.chessboards[i], x, y);
      hit->normal_w = o.R_w_o.col(2);
    }
  }

  // Box obstacles (§5.4): the entry face of each box (slab method in the box frame), its
  // texture seeded per face so that every face looks different.
  void HitBoxes(const Eigen::Vector3d& d_w, Hit* hit) const {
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
      if (miss || axis < 0 || !(t_enter > kMinRayDistance && t_enter < hit->t)) continue;
      hit->t = t_enter;
      const Eigen::Vector3d p = o.p_o_c + t_enter * d;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const uint64_t face =
          static_cast<uint64_t>(i) * 6 + static_cast<uint64_t>(axis) * 2 + (d(axis) > 0 ? 1 : 0);
      const double n =
          box.noise_amplitude == 0.0 ? 0.0 : Texture(p(a), p(b), box.noise_scale, SplitMix64(face));
      hit->color = box.color_bgr * (1.0 + box.noise_amplitude * n);
      hit->normal_w = o.R_w_o.col(axis);
    }
  }

  // Printed plates (§5.4.1 coloured bands, AprilTags): the plate plane z = 0 within its
  // rectangle, coloured by the last of its rectangles that contains the hit (later rectangles
  // are printed on top).
  void HitPlates(const Eigen::Vector3d& d_w, Hit* hit) const {
    for (size_t i = 0; i < plates_.size(); ++i) {
      const PreparedObject& o = plates_[i];
      const RenderPlate& plate = scene_.plates[i];
      const Eigen::Vector3d d = o.R_o_w * d_w;
      if (std::abs(d.z()) < 1e-15) continue;
      const double t = -o.p_o_c.z() / d.z();
      if (!(t > kMinRayDistance && t < hit->t)) continue;
      const double x = o.p_o_c.x() + t * d.x(), y = o.p_o_c.y() + t * d.y();
      if (std::abs(x) > 0.5 * plate.width || std::abs(y) > 0.5 * plate.height) continue;
      hit->t = t;
      hit->color = plate.color_bgr;
      for (auto it = plate.rects.rbegin(); it != plate.rects.rend(); ++it) {
        if (x >= it->min_xy.x() && x < it->max_xy.x() && y >= it->min_xy.y() && y < it->max_xy.y()) {
          hit->color = it->color_bgr;
          break;
        }
      }
      hit->normal_w = o.R_w_o.col(2);
    }
  }

  // The segments of the painted lines (§3.3) in a grid over the ground, so that a ground hit
  // tests only the segments near it; bounding boxes slightly enlarged against rounding, later
  // lines first so that the first hit in a cell is the one drawn on top.
  void BuildLineGrid() {
    constexpr double kSlack = 1e-9;
    std::vector<GroundGrid::Box> boxes;
    for (int l = static_cast<int>(scene_.lines.size()) - 1; l >= 0; --l) {
      const RenderPaintedLine& line = scene_.lines[l];
      const double r = 0.5 * line.width + kSlack;
      for (size_t i = 0; i + 1 < line.points_xy.size(); ++i) {
        Segment seg;
        seg.a = line.points_xy[i];
        seg.ab = line.points_xy[i + 1] - line.points_xy[i];
        seg.len2 = seg.ab.squaredNorm();
        seg.half_width = 0.5 * line.width;
        seg.line = l;
        const Eigen::Vector2d lo = line.points_xy[i].cwiseMin(line.points_xy[i + 1]);
        const Eigen::Vector2d hi = line.points_xy[i].cwiseMax(line.points_xy[i + 1]);
        boxes.push_back(
            {(lo.array() - r).matrix(), (hi.array() + r).matrix(), static_cast<int>(segments_.size())});
        segments_.push_back(seg);
      }
    }
    line_grid_.Build(boxes);
  }

  // The no-step patches (§5.3.1) in a grid over the ground, later patches first (as lines).
  void BuildPatchGrid() {
    constexpr double kSlack = 1e-9;
    std::vector<GroundGrid::Box> boxes;
    for (int k = static_cast<int>(scene_.patches.size()) - 1; k >= 0; --k) {
      const std::vector<Eigen::Vector2d>& polygon = scene_.patches[k].polygon_xy;
      Eigen::Vector2d lo = polygon[0], hi = polygon[0];
      for (const Eigen::Vector2d& q : polygon) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      boxes.push_back({(lo.array() - kSlack).matrix(), (hi.array() + kSlack).matrix(), k});
    }
    patch_grid_.Build(boxes);
  }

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
    const int *begin, *end;
    if (line_grid_.Lookup(x, y, &begin, &end)) {
      const Eigen::Vector2d p(x, y);
      for (const int* it = begin; it != end; ++it) {
        const Segment& seg = segments_[*it];
        const double s = seg.len2 > 0.0 ? std::clamp((p - seg.a).dot(seg.ab) / seg.len2, 0.0, 1.0) : 0.0;
        if ((seg.a + s * seg.ab - p).norm() <= seg.half_width) return scene_.lines[seg.line].color_bgr;
      }
    }
    if (patch_grid_.Lookup(x, y, &begin, &end)) {
      for (const int* it = begin; it != end; ++it) {
        if (InsidePolygon(scene_.patches[*it].polygon_xy, x, y)) return scene_.patches[*it].color_bgr;
      }
    }
    const RenderGround& g = scene_.ground;
    if (g.noise_amplitude == 0.0) return g.color_bgr;
    const double n =
        ground_noise_ ? ground_noise_->Texture(x, y) : Texture(x, y, g.noise_scale, g.noise_seed);
    return g.color_bgr * (1.0 + g.noise_amplitude * n);
  }

  static Eigen::Vector3d BoardColor(const RenderChessboard& b, double x, double y) {
    const double s = b.square_size;
    // Squares span [-s, cols s] x [-s, rows s]; the rest of the board is the white border.
    if (x < -s || y < -s || x > b.cols * s || y > b.rows * s) return b.light_bgr;
    const int i = std::min(b.cols, static_cast<int>(std::floor(x / s)) + 1);
    const int j = std::min(b.rows, static_cast<int>(std::floor(y / s)) + 1);
    return (i + j) % 2 == 0 ? b.dark_bgr : b.light_bgr;
  }

  struct Segment {
    Eigen::Vector2d a, ab;
    double len2 = 0.0, half_width = 0.0;
    int line = 0;
  };

  const RenderScene& scene_;
  const GroundNoise* ground_noise_;
  std::vector<Segment> segments_;
  bool ground_only_ = false;
  double ground_shade_up_ = 1.0, ground_shade_down_ = 1.0;
  GroundGrid line_grid_, patch_grid_;
  Eigen::Matrix3d R_w_c_;
  Eigen::Vector3d p_w_c_;
  Eigen::Vector3d light_w_;
  std::vector<PreparedObject> boards_;
  std::vector<PreparedObject> boxes_;
  std::vector<PreparedObject> plates_;
  std::vector<Eigen::Vector2d> board_min_, board_max_;
};

}  // namespace

struct CameraRenderer::NoiseCache {
  std::mutex mutex;
  std::shared_ptr<const GroundNoise> ground;

  std::shared_ptr<const GroundNoise> For(const RenderGround& g, const Eigen::Vector3d& p_w_c) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!ground || !ground->Fits(g, p_w_c)) {
      auto noise = std::make_shared<GroundNoise>();
      noise->Build(g, p_w_c);
      ground = std::move(noise);
    }
    return ground;
  }
};

CameraRenderer::CameraRenderer(const PinholeRadtand& camera, const CameraRendererOptions& options)
    : camera_(camera), options_(options), noise_cache_(std::make_shared<NoiseCache>()) {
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
  cv::Mat image;
  RenderLinearInto(scene, T_w_c, &image);
  return image;
}

void CameraRenderer::RenderLinearInto(const RenderScene& scene, const Rigid3d& T_w_c, cv::Mat* out) const {
  std::string error;
  if (!scene.IsValid(&error)) throw std::invalid_argument("RenderScene: " + error);
  const int w = options_.image_width, h = options_.image_height;
  const int per_pixel = options_.supersampling * options_.supersampling;
  std::shared_ptr<const GroundNoise> ground_noise;
  if (scene.ground.enabled && scene.ground.noise_amplitude != 0.0 && T_w_c.t.allFinite() &&
      (T_w_c.t.head<2>().array().abs() < 1e6 * scene.ground.noise_scale).all()) {
    ground_noise = noise_cache_->For(scene.ground, T_w_c.t);
  }
  const FrameTracer tracer(scene, T_w_c, ground_noise.get());
  out->create(h, w, CV_32FC3);
  cv::Mat& image = *out;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      cv::Vec3f* row = image.ptr<cv::Vec3f>(v);
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3f* rays = &rays_c_[(static_cast<size_t>(v) * w + u) * per_pixel];
        if (per_pixel == 1) {
          const Eigen::Vector3d c = tracer.Trace(rays[0]);
          row[u] = cv::Vec3f(static_cast<float>(c(0)), static_cast<float>(c(1)), static_cast<float>(c(2)));
          continue;
        }
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int k = 0; k < per_pixel; ++k) sum += tracer.Trace(rays[k]);
        sum /= per_pixel;
        row[u] =
            cv::Vec3f(static_cast<float>(sum(0)), static_cast<float>(sum(1)), static_cast<float>(sum(2)));
      }
    }
  });
}

cv::Mat CameraRenderer::Render(const RenderScene& scene, const Rigid3d& T_w_c,
                               const PhotometricOptions& photometric) const {
  std::string error;
  if (!photometric.IsValid(&error)) throw std::invalid_argument(error);
  thread_local cv::Mat linear;
  RenderLinearInto(scene, T_w_c, &linear);
  return ApplyPhotometricEffects(linear, photometric);
}

}  // namespace freedog
