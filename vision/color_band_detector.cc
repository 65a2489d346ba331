#include "vision/color_band_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/color_band_corners.h"
#include "vision/corner_covariance.h"

namespace freedog {

bool ColorBandDetectorOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "ColorBandDetectorOptions: " + what;
    return false;
  };
  if (!(seed_min_ratio > 1.0)) return fail("seed_min_ratio must be > 1");
  if (!(seed_min_saturation >= 0.0 && seed_min_saturation < 1.0))
    return fail("seed_min_saturation must be in [0, 1)");
  if (seed_min_value < 0 || seed_min_value > 255) return fail("seed_min_value must be in [0, 255]");
  if (min_seed_neighbors < 0 || min_seed_neighbors > 8) return fail("min_seed_neighbors must be in [0, 8]");
  if (!(grow_max_chromaticity_distance >= 0.0) || !(grow_min_ratio >= 1.0)) {
    return fail("grow_max_chromaticity_distance must be >= 0 and grow_min_ratio >= 1");
  }
  if (min_blob_pixels < 1) return fail("min_blob_pixels must be positive");
  if (!(max_area_ratio >= 1.0) || !(max_link_distance > 0.0) || !(max_link_angle >= 0.0) ||
      !(max_link_length_ratio >= 1.0)) {
    return fail("grouping limits must be positive (ratios >= 1)");
  }
  if (!(edge_search_px >= 1.0) || !(edge_refine_search_px >= 1.0) || !(corner_margin_px >= 0.0) ||
      !(edge_min_contrast >= 0.0)) {
    return fail("edge search lengths must be >= 1 px, margins and contrast >= 0");
  }
  if (min_edge_samples < 2 || max_edge_samples < min_edge_samples) {
    return fail("need 2 <= min_edge_samples <= max_edge_samples");
  }
  if (refinement_passes < 1 || refinement_passes > 10) return fail("refinement_passes must be in [1, 10]");
  if (min_eigen_window_px < 1) return fail("min_eigen_window_px must be positive");
  if (!(max_homography_rms_px > 0.0)) return fail("max_homography_rms_px must be positive");
  if (!(min_backing_ratio >= 0.0 && min_backing_ratio <= 1.0))
    return fail("min_backing_ratio must be in [0, 1]");
  return true;
}

ColorBandDetector::ColorBandDetector(ColorBandMarkerLibrary library, const ColorBandDetectorOptions& options,
                                     std::optional<PinholeRadtand> camera)
    : library_(std::move(library)), options_(options), camera_(std::move(camera)) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (!library_.IsValid(&error)) throw std::invalid_argument(error);
  if (camera_ && !freedog::IsValid(*camera_, &error))
    throw std::invalid_argument("ColorBandDetector: " + error);
}

namespace {

constexpr uint8_t kNone = 0xff;

void CheckImage(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("ColorBandDetector: empty image (unreadable file?)");
  if (image.type() != CV_8UC3) {
    throw std::invalid_argument("ColorBandDetector: expected an 8-bit BGR image (CV_8UC3), got type " +
                                std::to_string(image.type()) + " with " + std::to_string(image.channels()) +
                                " channel(s)");
  }
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

// Blob with its pixels (indices into the image), after steps 1-4.
struct BlobData {
  ColorBlob blob;
  std::vector<int> pixels;
};

// Step 1 (§5.4.1): conservative colour seeds. (*cls)[p] becomes the colour (R, G, B = 0, 1,
// 2) of every seed and kNone elsewhere; *seeds lists the seeds in raster order.
void SeedPixels(const cv::Mat& image, const ColorBandDetectorOptions& o, std::vector<uint8_t>* cls,
                std::vector<int>* seeds) {
  const int w = image.cols, h = image.rows;
  // Integer forms of the ratio tests: x * 256 >= ratio256 * y.
  const int ratio256 = static_cast<int>(std::ceil(o.seed_min_ratio * 256.0));
  const int sat256 = static_cast<int>(std::ceil(o.seed_min_saturation * 256.0));
  const int min_value = o.seed_min_value;
  cls->assign(static_cast<size_t>(w) * h, kNone);
  seeds->clear();
  seeds->reserve(4096);
  for (int v = 0; v < h; ++v) {
    const uint8_t* row = image.ptr<uint8_t>(v);
    uint8_t* crow = &(*cls)[static_cast<size_t>(v) * w];
    for (int u = 0; u < w; ++u) {
      const int b = row[3 * u], g = row[3 * u + 1], r = row[3 * u + 2];
      int mx, mo, mn, c;
      if (r >= g && r >= b) {
        mx = r, mo = std::max(g, b), mn = std::min(g, b), c = 0;
      } else if (g >= b) {
        mx = g, mo = std::max(r, b), mn = std::min(r, b), c = 1;
      } else {
        mx = b, mo = std::max(r, g), mn = std::min(r, g), c = 2;
      }
      if (mx < min_value || mx * 256 < ratio256 * mo || (mx - mn) * 256 < sat256 * mx) continue;
      crow[u] = static_cast<uint8_t>(c);
      seeds->push_back(v * w + u);
    }
  }
}

// Step 2 (§5.4.1): the seeds with at least `min_seed_neighbors` of their 8 neighbours seeded
// with the same colour (counted on the unmodified seed image). Clears every seed from *cls.
std::vector<int> KeepSupportedSeeds(const std::vector<int>& seeds, int w, int h,
                                    const ColorBandDetectorOptions& o, std::vector<uint8_t>* cls_image) {
  const std::vector<uint8_t>& cls = *cls_image;
  std::vector<int> kept;
  kept.reserve(seeds.size());
  for (int p : seeds) {
    const int u = p % w, v = p / w;
    if (u == 0 || v == 0 || u == w - 1 || v == h - 1) continue;
    const uint8_t c = cls[p];
    const int count = (cls[p - w - 1] == c) + (cls[p - w] == c) + (cls[p - w + 1] == c) + (cls[p - 1] == c) +
                      (cls[p + 1] == c) + (cls[p + w - 1] == c) + (cls[p + w] == c) + (cls[p + w + 1] == c);
    if (count >= o.min_seed_neighbors) kept.push_back(p);
  }
  for (int p : seeds) (*cls_image)[p] = kNone;
  return kept;
}

// Regions grown from the kept seeds (step 3): per pixel its colour and the seed whose set it
// joined, the union-find forest over the seeds, and every labelled pixel in growth order.
struct Regions {
  std::vector<uint8_t> cls;
  std::vector<int> label;   // seed index of every labelled pixel, -1 elsewhere
  std::vector<int> parent;  // union-find over the seeds
  std::vector<int> queue;   // the labelled pixels, seeds first
};

// Step 3 (§5.4.1 steps 1-3): seeded region growing with union-find. A popped pixel adds its
// unlabelled 4-neighbours near the chromaticity of the seed that started its set and still
// dominated by its colour, and unites its set with neighbouring sets of the same colour.
// `regions->cls` comes in cleared of seeds (KeepSupportedSeeds).
void GrowRegions(const cv::Mat& image, const ColorBandDetectorOptions& o, const std::vector<int>& kept,
                 Regions* regions) {
  const int w = image.cols, h = image.rows, n = w * h;
  std::vector<uint8_t>& cls = regions->cls;
  std::vector<int>& label = regions->label;
  std::vector<int>& parent = regions->parent;
  // Re-mark the kept seeds with their colour (recomputed from the image: cheap and exact).
  // Chromaticity (b, g, r) / (b + g + r) of every kept seed.
  std::vector<Eigen::Vector3f> seed_chroma(kept.size());
  label.assign(static_cast<size_t>(n), -1);
  for (size_t i = 0; i < kept.size(); ++i) {
    const int p = kept[i];
    const cv::Vec3b px = image.at<cv::Vec3b>(p / w, p % w);
    const int b = px[0], g = px[1], r = px[2];
    seed_chroma[i] = Eigen::Vector3f(b, g, r) / static_cast<float>(b + g + r);
    cls[p] = static_cast<uint8_t>((r >= g && r >= b) ? 0 : (g >= b ? 1 : 2));
    label[p] = static_cast<int>(i);
  }
  parent.resize(kept.size());
  for (size_t i = 0; i < kept.size(); ++i) parent[i] = static_cast<int>(i);
  std::vector<int>& queue = regions->queue;
  queue = kept;
  queue.reserve(kept.size() * 2 + 16);
  const float d2max = static_cast<float>(o.grow_max_chromaticity_distance * o.grow_max_chromaticity_distance);
  const int grow256 = static_cast<int>(std::ceil(o.grow_min_ratio * 256.0));
  for (size_t head = 0; head < queue.size(); ++head) {
    const int p = queue[head];
    const int set = label[p];
    const uint8_t c = cls[p];
    const Eigen::Vector3f& sc = seed_chroma[set];
    const int u = p % w, v = p / w;
    const int neighbours[4] = {u > 0 ? p - 1 : -1, u < w - 1 ? p + 1 : -1, v > 0 ? p - w : -1,
                               v < h - 1 ? p + w : -1};
    for (int q : neighbours) {
      if (q < 0) continue;
      if (label[q] < 0) {
        const uint8_t* px = image.ptr<uint8_t>(0) + static_cast<size_t>(q / w) * image.step + 3 * (q % w);
        const int sum = px[0] + px[1] + px[2];
        if (sum == 0) continue;
        const float inv = 1.0f / static_cast<float>(sum);
        const float db = px[0] * inv - sc[0], dg = px[1] * inv - sc[1], dr = px[2] * inv - sc[2];
        if (db * db + dg * dg + dr * dr > d2max) continue;
        // Channel index of colour c (R, G, B = 0, 1, 2) in BGR order is 2 - c.
        const int own = px[2 - c];
        int other = 0;
        for (int k = 0; k < 3; ++k) {
          if (k != 2 - c) other = std::max<int>(other, px[k]);
        }
        if (own * 256 < grow256 * other) continue;
        label[q] = set;
        cls[q] = c;
        queue.push_back(q);
      } else if (cls[q] == c) {
        const int a = Find(parent, set), b = Find(parent, label[q]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
}

// Step 4 (§5.4.1): one blob per union-find set of at least `min_blob_pixels` and at most
// `max_blob_pixels` pixels, with its colour, area and centroid. regions->label becomes the
// blob image in place (blob index per pixel, -1 elsewhere).
std::vector<BlobData> CollectBlobs(const std::vector<int>& kept, int w, const ColorBandDetectorOptions& o,
                                   int max_blob_pixels, Regions* regions) {
  std::vector<int>& parent = regions->parent;
  std::vector<int>& label = regions->label;
  std::vector<int> root_blob(kept.size(), -1);
  std::vector<int> root_area(kept.size(), 0);
  for (int p : regions->queue) ++root_area[Find(parent, label[p])];
  std::vector<BlobData> blobs;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (parent[i] != static_cast<int>(i)) continue;
    if (root_area[i] < o.min_blob_pixels || root_area[i] > max_blob_pixels) continue;
    root_blob[i] = static_cast<int>(blobs.size());
    BlobData b;
    b.blob.color = static_cast<BandColor>(regions->cls[kept[i]]);
    b.pixels.reserve(root_area[i]);
    blobs.push_back(std::move(b));
  }
  // Unlabelled pixels are already -1.
  for (int p : regions->queue) {
    const int b = root_blob[Find(parent, label[p])];
    label[p] = b;
    if (b >= 0) blobs[b].pixels.push_back(p);
  }
  for (BlobData& b : blobs) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int p : b.pixels) sum += Eigen::Vector2d(p % w, p / w);
    b.blob.area = static_cast<int>(b.pixels.size());
    b.blob.centroid = sum / b.blob.area;
  }
  return blobs;
}

// Steps 1-4 of the header. `blob_of_pixel` (optional) receives, per pixel, the blob index
// or -1.
std::vector<BlobData> SegmentBlobs(const cv::Mat& image, const ColorBandDetectorOptions& o,
                                   int max_blob_pixels, std::vector<int>* blob_of_pixel) {
  Regions regions;
  std::vector<int> seeds;
  SeedPixels(image, o, &regions.cls, &seeds);
  const std::vector<int> kept = KeepSupportedSeeds(seeds, image.cols, image.rows, o, &regions.cls);
  GrowRegions(image, o, kept, &regions);
  std::vector<BlobData> blobs = CollectBlobs(kept, image.cols, o, max_blob_pixels, &regions);
  if (blob_of_pixel) *blob_of_pixel = std::move(regions.label);
  return blobs;
}

// Step 5 (§5.4.1), links: pairs of blobs similar in area and whose centroids are close relative to
// their size.
std::vector<std::vector<int>> LinkBlobs(const std::vector<BlobData>& blobs,
                                        const ColorBandDetectorOptions& o) {
  const int nb = static_cast<int>(blobs.size());
  std::vector<std::vector<int>> links(nb);
  for (int i = 0; i < nb; ++i) {
    for (int j = i + 1; j < nb; ++j) {
      const double ai = blobs[i].blob.area, aj = blobs[j].blob.area;
      if (std::max(ai, aj) > o.max_area_ratio * std::min(ai, aj)) continue;
      const double dist = (blobs[i].blob.centroid - blobs[j].blob.centroid).norm();
      if (dist > o.max_link_distance * std::sqrt(std::max(ai, aj))) continue;
      links[i].push_back(j);
      links[j].push_back(i);
    }
  }
  return links;
}

// A chain of linked blobs whose colour order is a marker's.
struct Candidate {
  std::vector<int> chain;  // blob per band, in band order
  const ColorBandMarker* marker = nullptr;
};

// Step 5 (§5.4.1), chains: paths of k linked blobs (k = every band count in the library) with
// consistent direction and spacing, whose colour order, read either way, is in the library.
std::vector<Candidate> FindChains(const std::vector<BlobData>& blobs,
                                  const std::vector<std::vector<int>>& links,
                                  const ColorBandMarkerLibrary& library, const ColorBandDetectorOptions& o) {
  const int nb = static_cast<int>(blobs.size());
  std::vector<Candidate> candidates;
  for (int k : library.BandCounts()) {
    std::vector<int> chain;
    std::function<void(int)> extend = [&](int depth) {
      if (depth == k) {
        if (chain.front() > chain.back()) return;  // each chain once, not also reversed
        std::string order;
        for (int b : chain) order += BandColorLetter(blobs[b].blob.color);
        bool reversed = false;
        const ColorBandMarker* m = library.FindByColorOrder(order, &reversed);
        if (!m || static_cast<int>(m->bands.size()) != k) return;
        Candidate c;
        c.chain = chain;
        if (reversed) std::reverse(c.chain.begin(), c.chain.end());
        c.marker = m;
        candidates.push_back(c);
        return;
      }
      const int last = chain.back();
      for (int next : links[last]) {
        if (std::find(chain.begin(), chain.end(), next) != chain.end()) continue;
        if (depth >= 2) {
          const Eigen::Vector2d s1 = blobs[last].blob.centroid - blobs[chain[depth - 2]].blob.centroid;
          const Eigen::Vector2d s2 = blobs[next].blob.centroid - blobs[last].blob.centroid;
          const double l1 = s1.norm(), l2 = s2.norm();
          if (l1 <= 0.0 || l2 <= 0.0) continue;
          if (std::max(l1, l2) > o.max_link_length_ratio * std::min(l1, l2)) continue;
          if (s1.dot(s2) < std::cos(o.max_link_angle) * l1 * l2) continue;
        }
        chain.push_back(next);
        extend(depth + 1);
        chain.pop_back();
      }
    };
    for (int start = 0; start < nb; ++start) {
      chain.assign(1, start);
      extend(1);
    }
  }
  return candidates;
}

// Step 6 (§5.4.1) on the blobs of the candidates: each blob's refined rectangle, fitted on first use
// and cached (a blob may be in several chains).
class BandQuads {
 public:
  BandQuads(const std::vector<BlobData>& blobs, const std::vector<int>& blob_of_pixel, int w, int h,
            const color_band::CornerFitter& fitter, const ColorBandDetectorOptions& o)
      : blobs_(blobs),
        blob_of_pixel_(blob_of_pixel),
        w_(w),
        h_(h),
        fitter_(fitter),
        o_(o),
        state_(blobs.size(), 0),
        quads_(blobs.size()) {}

  // Whether blob b has a rectangle (then quad(b) holds it).
  bool Fit(int b) {
    if (state_[b] != 0) return state_[b] > 0;
    state_[b] = -1;
    std::array<Eigen::Vector2d, 4> q;
    if (!color_band::InitialQuad(blobs_[b].pixels, blob_of_pixel_, b, w_, h_, &q)) return false;
    for (int pass = 0; pass < o_.refinement_passes; ++pass) {
      if (!fitter_.Refine(&q, pass == 0 ? o_.edge_search_px : o_.edge_refine_search_px)) return false;
    }
    if (o_.min_eigen_refinement) fitter_.MinEigenRefine(&q);
    // Clockwise on screen (positive shoelace area with y down), a fixed cyclic orientation.
    double area = 0.0;
    for (int i = 0; i < 4; ++i) area += q[i].x() * q[(i + 1) % 4].y() - q[(i + 1) % 4].x() * q[i].y();
    if (area < 0.0) std::swap(q[1], q[3]);
    quads_[b] = q;
    state_[b] = 1;
    return true;
  }
  const std::array<Eigen::Vector2d, 4>& quad(int b) const { return quads_[b]; }

 private:
  const std::vector<BlobData>& blobs_;
  const std::vector<int>& blob_of_pixel_;
  const int w_, h_;
  const color_band::CornerFitter& fitter_;
  const ColorBandDetectorOptions& o_;
  std::vector<int> state_;  // 0 not tried, 1 ok, -1 failed
  std::vector<std::array<Eigen::Vector2d, 4>> quads_;
};

// Step 7 (§5.4.1), order: every band's corners in the marker-frame order of color_band_marker.h
// (starting top-left, seen from the front with the chain running along marker +x), band
// after band, into d->corners; their fitting-plane coordinates into *plane_points.
void OrderCorners(const Candidate& c, const std::vector<BlobData>& blobs, const BandQuads& quads,
                  const color_band::CornerFitter& fitter, MarkerDetection* d,
                  std::vector<cv::Point2f>* plane_points) {
  const Eigen::Vector2d u =
      (blobs[c.chain.back()].blob.centroid - blobs[c.chain.front()].blob.centroid).normalized();
  // Marker +y in the image when seen from the front (image y points down).
  const Eigen::Vector2d y_img(u.y(), -u.x());
  for (int b : c.chain) {
    const std::array<Eigen::Vector2d, 4>& q = quads.quad(b);
    const Eigen::Vector2d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    int start = 0;
    double best = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      const double s = (q[i] - centre).dot(y_img - u);  // top-left: up and back along the row
      if (s > best) best = s, start = i;
    }
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d& p = q[(start + i) % 4];
      d->corners.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      Eigen::Vector2d xy;
      fitter.ToPlane(p, &xy);
      plane_points->emplace_back(static_cast<float>(xy.x()), static_cast<float>(xy.y()));
    }
  }
}

// Step 7, occlusion: edge samples of every band side from the per-band corners into
// *samples (samples[4 i + j]: side j of band i), with the intensity just outside each side.
// All sides of a printed marker look out on the same light backing, so a side whose outside
// is much darker than the others' is an occluder's edge cutting the bands (the cut bands still
// fit a homography, with a wrong shape): false then, or when no side has samples.
bool SampleSidesOnBacking(const MarkerDetection& d, size_t num_bands, const color_band::CornerFitter& fitter,
                          const ColorBandDetectorOptions& o,
                          std::vector<std::vector<Eigen::Vector2d>>* samples) {
  samples->assign(d.corners.size(), {});
  std::vector<float> side_backing;
  for (size_t band = 0; band < num_bands; ++band) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int j = 0; j < 4; ++j)
      centre += Eigen::Vector2d(d.corners[4 * band + j].x, d.corners[4 * band + j].y);
    centre *= 0.25;
    for (int j = 0; j < 4; ++j) {
      const cv::Point2f& a = d.corners[4 * band + j];
      const cv::Point2f& b = d.corners[4 * band + (j + 1) % 4];
      std::vector<float> outer;
      fitter.SampleSide(Eigen::Vector2d(a.x, a.y), Eigen::Vector2d(b.x, b.y), centre, o.edge_refine_search_px,
                        &(*samples)[4 * band + j], &outer, o.joint_refinement ? 2.0 : 1.0);
      if (outer.empty()) continue;
      std::nth_element(outer.begin(), outer.begin() + outer.size() / 2, outer.end());
      side_backing.push_back(outer[outer.size() / 2]);
    }
  }
  if (side_backing.empty()) return false;
  const auto [lowest, highest] = std::minmax_element(side_backing.begin(), side_backing.end());
  return *lowest >= o.min_backing_ratio * *highest;
}

// Step 7, joint refinement: all corners re-estimated together through one homography fitted
// to the edge samples of every band side (color_band::RefineMarkerHomography), started from
// the homography of the per-band corners; kept only if every corner stays within 2 px.
void RefineCornersJointly(const ColorBandMarker& marker, const std::vector<cv::Point2f>& plane_points,
                          const std::vector<std::vector<Eigen::Vector2d>>& samples,
                          const color_band::CornerFitter& fitter, MarkerDetection* d) {
  const double scale = marker.Length();
  std::vector<cv::Point2f> plane_m;
  for (const Eigen::Vector3d& p : d->corners_marker) {
    plane_m.emplace_back(static_cast<float>(p.x() / scale), static_cast<float>(p.y() / scale));
  }
  const cv::Mat Hcv = cv::findHomography(plane_m, plane_points, 0);
  if (Hcv.empty()) return;
  Eigen::Matrix3d H;
  for (int r = 0; r < 3; ++r) {
    for (int q = 0; q < 3; ++q) H(r, q) = Hcv.at<double>(r, q);
  }
  if (!color_band::RefineMarkerHomography(d->corners_marker, scale, samples, &H)) return;
  std::vector<cv::Point2f> refined;
  bool ok_all = true;
  for (size_t i = 0; i < d->corners.size(); ++i) {
    const Eigen::Vector3d m(d->corners_marker[i].x() / scale, d->corners_marker[i].y() / scale, 1.0);
    const Eigen::Vector3d x = H * m;
    const Eigen::Vector2d px = fitter.FromPlane(x.head<2>() / x.z());
    if (!px.allFinite() || (px - Eigen::Vector2d(d->corners[i].x, d->corners[i].y)).norm() > 2.0)
      ok_all = false;
    refined.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  if (ok_all) d->corners = refined;
}

// A detection with the blobs it was made of.
struct Scored {
  MarkerDetection detection;
  std::vector<int> chain;
};

// Step 7, acceptance: best first (lowest homography RMS), each blob used once; sorted by id.
std::vector<MarkerDetection> AcceptBestFirst(std::vector<Scored> scored, int num_blobs) {
  std::sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) {
    return a.detection.homography_rms_px < b.detection.homography_rms_px;
  });
  std::vector<bool> used(num_blobs, false);
  std::vector<MarkerDetection> out;
  for (const Scored& s : scored) {
    bool free = true;
    for (int b : s.chain) free = free && !used[b];
    if (!free) continue;
    for (int b : s.chain) used[b] = true;
    out.push_back(s.detection);
  }
  std::sort(out.begin(), out.end(),
            [](const MarkerDetection& a, const MarkerDetection& b) { return a.id < b.id; });
  return out;
}

}  // namespace

std::vector<ColorBlob> ColorBandDetector::FindBlobs(const cv::Mat& image) const {
  CheckImage(image);
  const std::vector<int> counts = library_.BandCounts();
  const int max_pixels = image.cols * image.rows / counts.front();
  std::vector<ColorBlob> out;
  for (const BlobData& b : SegmentBlobs(image, options_, max_pixels, nullptr)) out.push_back(b.blob);
  return out;
}

std::vector<MarkerDetection> ColorBandDetector::Detect(const cv::Mat& image) const {
  CheckImage(image);
  const ColorBandDetectorOptions& o = options_;
  const int w = image.cols, h = image.rows;
  std::vector<int> blob_of_pixel;
  const std::vector<BlobData> blobs =
      SegmentBlobs(image, o, w * h / library_.BandCounts().front(), &blob_of_pixel);
  const std::vector<Candidate> candidates = FindChains(blobs, LinkBlobs(blobs, o), library_, o);
  const color_band::CornerFitter fitter(image, o, camera_);
  BandQuads quads(blobs, blob_of_pixel, w, h, fitter, o);
  std::vector<Scored> scored;
  for (const Candidate& c : candidates) {
    bool ok = true;
    for (int b : c.chain) ok = ok && quads.Fit(b);
    if (!ok) continue;
    MarkerDetection d;
    d.id = c.marker->id;
    d.family = family();
    d.corners_marker = c.marker->Corners();
    std::vector<cv::Point2f> plane_points;
    OrderCorners(c, blobs, quads, fitter, &d, &plane_points);
    d.homography_rms_px = HomographyRms(d.corners_marker, plane_points, camera_ ? camera_->fx : 1.0);
    if (!(d.homography_rms_px <= o.max_homography_rms_px)) continue;
    std::vector<std::vector<Eigen::Vector2d>> samples;
    if (!SampleSidesOnBacking(d, c.chain.size(), fitter, o, &samples)) continue;
    if (o.joint_refinement) RefineCornersJointly(*c.marker, plane_points, samples, fitter, &d);
    scored.push_back({d, c.chain});
  }
  std::vector<MarkerDetection> accepted = AcceptBestFirst(std::move(scored), static_cast<int>(blobs.size()));
  for (MarkerDetection& d : accepted) d.corner_covariances = CornerCovariances(image, d.corners);
  return accepted;
}

}  // namespace freedog
