#include "vision/apriltag_detector.h"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

#include "vision/corner_covariance.h"

namespace freedog {

std::string AprilTagFamilyName(AprilTagFamily family) {
  return family == AprilTagFamily::kTag36h11 ? "tag36h11" : "tagStandard41h12";
}

std::optional<AprilTagFamily> AprilTagFamilyFromName(const std::string& name) {
  for (AprilTagFamily f : {AprilTagFamily::kTag36h11, AprilTagFamily::kTagStandard41h12}) {
    if (name == AprilTagFamilyName(f)) return f;
  }
  return std::nullopt;
}

bool AprilTagDetectorOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "AprilTagDetectorOptions: " + what;
    return false;
  };
  if (!(tag_size > 0.0) || !std::isfinite(tag_size)) return fail("tag_size must be positive");
  if (!(quad_decimate >= 1.0)) return fail("quad_decimate must be >= 1");
  if (!(quad_sigma >= 0.0)) return fail("quad_sigma must be >= 0");
  if (num_threads < 1) return fail("num_threads must be positive");
  if (max_hamming < 0 || max_hamming > 3) return fail("max_hamming must be in [0, 3]");
  if (!(min_decision_margin >= 0.0)) return fail("min_decision_margin must be >= 0");
  return true;
}

namespace {

apriltag_family_t* CreateFamily(AprilTagFamily family) {
  return family == AprilTagFamily::kTag36h11 ? tag36h11_create() : tagStandard41h12_create();
}

void DestroyFamily(AprilTagFamily family, apriltag_family_t* f) {
  if (family == AprilTagFamily::kTag36h11) {
    tag36h11_destroy(f);
  } else {
    tagStandard41h12_destroy(f);
  }
}

}  // namespace

struct AprilTagDetector::Impl {
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  std::mutex mutex;
};

AprilTagDetector::AprilTagDetector(const AprilTagDetectorOptions& options)
    : options_(options), impl_(new Impl) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  impl_->family = CreateFamily(options_.family);
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, options_.max_hamming);
  impl_->detector->quad_decimate = static_cast<float>(options_.quad_decimate);
  impl_->detector->quad_sigma = static_cast<float>(options_.quad_sigma);
  impl_->detector->nthreads = options_.num_threads;
  impl_->detector->refine_edges = options_.refine_edges;
}

AprilTagDetector::~AprilTagDetector() {
  if (impl_->detector) apriltag_detector_destroy(impl_->detector);
  if (impl_->family) DestroyFamily(options_.family, impl_->family);
}

std::vector<MarkerDetection> AprilTagDetector::Detect(const cv::Mat& image) const {
  if (image.empty()) throw std::invalid_argument("AprilTagDetector: empty image (unreadable file?)");
  cv::Mat grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC1) {
    grey = image.isContinuous() ? image : image.clone();
  } else {
    throw std::invalid_argument("AprilTagDetector: expected an 8-bit grey or BGR image, got type " +
                                std::to_string(image.type()));
  }
  image_u8_t im = {grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  std::vector<MarkerDetection> out;
  const double h = 0.5 * options_.tag_size;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  zarray_t* detections = apriltag_detector_detect(impl_->detector, &im);
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, i, &det);
    if (det->hamming > options_.max_hamming || det->decision_margin < options_.min_decision_margin) continue;
    MarkerDetection d;
    d.id = det->id;
    d.family = family();
    // libapriltag lists p[0..3] at tag coordinates (-1, 1), (1, 1), (1, -1), (-1, -1) with
    // its y axis pointing down the printed pattern: bottom-left, bottom-right, top-right,
    // top-left in M. Reorder to top-left, top-right, bottom-right, bottom-left.
    const int order[4] = {3, 2, 1, 0};
    // libapriltag puts pixel centres at half-integer coordinates; OpenCV (and this project)
    // at integers.
    for (int k : order) {
      d.corners.emplace_back(static_cast<float>(det->p[k][0] - 0.5), static_cast<float>(det->p[k][1] - 0.5));
    }
    d.corners_marker = {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
                        Eigen::Vector3d(-h, -h, 0)};
    d.homography_rms_px = HomographyRms(d.corners_marker, d.corners);
    d.corner_covariances = CornerCovariances(grey, d.corners);
    out.push_back(d);
  }
  apriltag_detections_destroy(detections);
  return out;
}

cv::Mat AprilTagCells(AprilTagFamily family, int id) {
  apriltag_family_t* f = CreateFamily(family);
  if (id < 0 || static_cast<uint32_t>(id) >= f->ncodes) {
    const uint32_t n = f->ncodes;
    DestroyFamily(family, f);
    throw std::out_of_range("AprilTagCells: id " + std::to_string(id) + " outside " +
                            AprilTagFamilyName(family) + " (0.." + std::to_string(n - 1) + ")");
  }
  image_u8_t* im = apriltag_to_image(f, id);
  cv::Mat cells(im->height, im->width, CV_8UC1);
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) cells.at<uint8_t>(y, x) = im->buf[y * im->stride + x] > 127 ? 255 : 0;
  }
  // libapriltag allocates the image and its buffer with calloc (image_u8_create_stride);
  // image_u8_destroy lives in the separate apriltag-utils library, so free them directly.
  free(im->buf);
  free(im);
  DestroyFamily(family, f);
  return cells;
}

int AprilTagBorderWidthCells(AprilTagFamily family) {
  apriltag_family_t* f = CreateFamily(family);
  const int w = f->width_at_border;
  DestroyFamily(family, f);
  return w;
}

}  // namespace freedog
