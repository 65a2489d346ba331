#include "vision/marker_tracker.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace freedog {

bool MarkerTrackerOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "MarkerTrackerOptions: " + what;
    return false;
  };
  if (window_px < 3 || window_px % 2 == 0) return fail("window_px must be odd and >= 3");
  if (max_pyramid_level < 0 || max_pyramid_level > 8) return fail("max_pyramid_level must be in [0, 8]");
  if (max_iterations < 1 || !(epsilon > 0.0)) return fail("max_iterations and epsilon must be positive");
  if (!(max_forward_backward_px > 0.0) || !(max_homography_rms_px > 0.0))
    return fail("thresholds must be positive");
  if (redetect_interval < 0) return fail("redetect_interval must be >= 0");
  return true;
}

MarkerTracker::MarkerTracker(const MarkerDetector& detector, const MarkerTrackerOptions& options,
                             std::optional<PinholeRadtand> camera)
    : detector_(detector), options_(options), camera_(std::move(camera)) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (camera_ && !freedog::IsValid(*camera_, &error)) throw std::invalid_argument("MarkerTracker: " + error);
}

void MarkerTracker::Reset() {
  previous_pyramid_.clear();
  tracks_.clear();
  frames_since_detection_ = 0;
}

double MarkerTracker::Coherence(const MarkerDetection& marker) const {
  if (!camera_) return HomographyRms(marker.corners_marker, marker.corners);
  std::vector<cv::Point2f> undistorted;
  for (const cv::Point2f& c : marker.corners) {
    Eigen::Vector3d ray;
    if (!Unproject(*camera_, Eigen::Vector2d(c.x, c.y), &ray)) return std::numeric_limits<double>::infinity();
    undistorted.emplace_back(static_cast<float>(ray.x()), static_cast<float>(ray.y()));
  }
  return HomographyRms(marker.corners_marker, undistorted, camera_->fx);
}

int MarkerTracker::Track(const std::vector<cv::Mat>& pyramid, std::vector<MarkerDetection>* tracked) const {
  tracked->clear();
  std::vector<cv::Point2f> points;
  for (const MarkerDetection& m : tracks_) points.insert(points.end(), m.corners.begin(), m.corners.end());
  if (points.empty()) return 0;
  const cv::Size window(options_.window_px, options_.window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.max_iterations,
                                  options_.epsilon);
  std::vector<cv::Point2f> forward, backward;
  std::vector<uchar> status_f, status_b;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, points, forward, status_f, err, window,
                           options_.max_pyramid_level, criteria);
  backward = points;
  cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, forward, backward, status_b, err, window,
                           options_.max_pyramid_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  const cv::Rect frame(0, 0, pyramid[0].cols, pyramid[0].rows);
  size_t k = 0;
  int lost = 0;
  for (const MarkerDetection& previous : tracks_) {
    MarkerDetection m = previous;
    bool ok = true;
    for (cv::Point2f& c : m.corners) {
      ok = ok && status_f[k] && status_b[k] &&
           cv::norm(backward[k] - points[k]) <= options_.max_forward_backward_px &&
           frame.contains(cv::Point(static_cast<int>(forward[k].x), static_cast<int>(forward[k].y)));
      c = forward[k++];
    }
    if (ok) {
      m.homography_rms_px = Coherence(m);
      ok = m.homography_rms_px <= options_.max_homography_rms_px;
    }
    if (ok) {
      tracked->push_back(m);
    } else {
      ++lost;
    }
  }
  return lost;
}

std::vector<MarkerDetection> MarkerTracker::Process(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("MarkerTracker: empty image (unreadable file?)");
  if (!previous_pyramid_.empty() && image.size() != previous_pyramid_[0].size()) {
    throw std::invalid_argument("MarkerTracker: image size changed between frames");
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 1) {
    grey = image;
  } else {
    throw std::invalid_argument("MarkerTracker: expected a 1- or 3-channel 8-bit image");
  }
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(grey, pyramid, cv::Size(options_.window_px, options_.window_px),
                              options_.max_pyramid_level, false);
  ++stats_.frames;
  std::vector<MarkerDetection> tracked;
  const bool due =
      options_.redetect_interval > 0 && frames_since_detection_ + 1 >= options_.redetect_interval;
  if (!tracks_.empty() && !due) {
    stats_.lost += Track(pyramid, &tracked);
  }
  if (!tracked.empty() && !due) {
    // Markers whose corners failed are dropped; the others go on (a marker leaving the view
    // must not force a detection per frame while the rest track well).
    tracks_ = tracked;
    ++stats_.tracked_frames;
    ++frames_since_detection_;
    last_detected_ = false;
  } else {
    tracks_ = detector_.Detect(image);
    ++stats_.detector_runs;
    frames_since_detection_ = 0;
    last_detected_ = true;
  }
  previous_pyramid_ = pyramid;
  return tracks_;
}

}  // namespace freedog
