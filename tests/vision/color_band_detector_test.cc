// The coloured-band marker library (YAML, validation) and detector (§5.4.1) on synthetic
// frames drawn through known homographies: ids, corner order and accuracy, several markers
// per image, exposure and white-balance invariance, and clear errors for bad input.
#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "kinematics/rotation.h"
#include "tests/vision/synthetic_marker_image.h"
#include "vision/color_band_detector.h"

namespace freedog {
namespace {

ColorBandMarkerLibrary Library() {
  ColorBandMarkerLibrary library;
  int id = 0;
  for (const std::string& order : CanonicalColorOrders(3)) {
    ColorBandMarker m;
    m.id = 10 + id++;
    for (char c : order) {
      ColorBand b;
      b.color = c == 'R' ? BandColor::kRed : (c == 'G' ? BandColor::kGreen : BandColor::kBlue);
      m.bands.push_back(b);
    }
    library.markers.push_back(m);
  }
  return library;
}

Eigen::Matrix3d K() {
  Eigen::Matrix3d k;
  k << 520, 0, 320, 0, 520, 240, 0, 0, 1;
  return k;
}

// Marker M seen from the front: M's x right, y up -> camera x right, y down, z away.
Eigen::Matrix3d FrontalRotation(const Eigen::Vector3d& tilt) {
  Eigen::Matrix3d R0;
  R0 << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return R0 * ExpSO3<double>(tilt);
}

TEST(ColorBandMarker, IdSpaceAndCorners) {
  EXPECT_EQ(CanonicalColorOrders(3).size(), 9u);
  EXPECT_EQ(CanonicalColorOrders(4).size(), 36u);
  const ColorBandMarkerLibrary library = Library();
  std::string error;
  EXPECT_TRUE(library.IsValid(&error)) << error;
  const ColorBandMarker& m = library.markers[0];
  EXPECT_NEAR(m.Length(), 3 * 0.03 + 2 * 0.03, 1e-12);
  const std::vector<Eigen::Vector3d> c = m.Corners();
  ASSERT_EQ(c.size(), 12u);
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(-0.075, 0.045, 0)));  // band 0 top-left
  EXPECT_TRUE(c[6].isApprox(Eigen::Vector3d(0.015, -0.045, 0)));  // band 1 bottom-right
  bool reversed = true;
  const std::string order = m.ColorOrder();
  EXPECT_EQ(library.FindByColorOrder(std::string(order.rbegin(), order.rend()), &reversed), &m);
  EXPECT_TRUE(reversed);
}

TEST(ColorBandMarker, LibraryRejectsAmbiguousOrders) {
  ColorBandMarkerLibrary library = Library();
  std::string error;
  ColorBandMarker palindrome = library.markers[0];
  palindrome.id = 99;
  palindrome.bands = {ColorBand{BandColor::kRed}, ColorBand{BandColor::kGreen}, ColorBand{BandColor::kRed}};
  library.markers.push_back(palindrome);
  EXPECT_FALSE(library.IsValid(&error));
  EXPECT_NE(error.find("palindromic"), std::string::npos) << error;
  library.markers.back().bands = {ColorBand{BandColor::kRed}, ColorBand{BandColor::kBlue},
                                  ColorBand{BandColor::kBlue}};
  EXPECT_FALSE(library.IsValid(&error));  // "BBR" reversed is in the library
  EXPECT_NE(error.find("reverse"), std::string::npos) << error;
}

TEST(ColorBandMarker, YamlRoundTripAndErrors) {
  ColorBandMarkerLibrary library = Library();
  library.markers[2].T_marker_object =
      Rigid3d(QuaternionExp<double>(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(0.01, 0.02, -0.12));
  library.markers[2].bands[1].width = 0.041;
  const std::string path = ::testing::TempDir() + "/markers.yaml";
  SaveColorBandMarkerLibrary(library, path);
  const ColorBandMarkerLibrary read = LoadColorBandMarkerLibrary(path);
  ASSERT_EQ(read.markers.size(), library.markers.size());
  EXPECT_EQ(read.markers[2].ColorOrder(), library.markers[2].ColorOrder());
  EXPECT_EQ(read.markers[2].bands[1].width, 0.041);
  EXPECT_TRUE(read.markers[2].T_marker_object.t.isApprox(library.markers[2].T_marker_object.t));
  EXPECT_LT(read.markers[2].T_marker_object.q.angularDistance(library.markers[2].T_marker_object.q), 1e-12);

  auto message = [](const std::string& text) {
    try {
      ParseColorBandMarkerLibrary(text, "lib.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("markers:\n  - id: 1\n    colors: RGX\n    band_sizes: [[0.03, 0.09], [0.03, 0.09], "
                    "[0.03, 0.09]]\n")
                .find("lib.yaml:3: markers[0].colors"),
            std::string::npos);
  EXPECT_NE(message("markers:\n  - id: 1\n    colors: RG\n    band_sizes: [[0.03, 0.09], [0.03, 0.09]]\n    "
                    "colour: x\n")
                .find("unknown key"),
            std::string::npos);
  EXPECT_NE(
      message("markers:\n  - id: 1\n    colors: RG\n    band_sizes: [[0.03, 0.09]]\n").find("band_sizes"),
      std::string::npos);
  EXPECT_NE(message("markers:\n  - id: 1\n    colors: RG\n    band_sizes: [[0.03, -0.09], [0.03, 0.09]]\n")
                .find("positive"),
            std::string::npos);
  EXPECT_THROW(LoadColorBandMarkerLibrary("/nonexistent/markers.yaml"), std::runtime_error);
}

TEST(ColorBandDetector, BadInputGivesClearMessages) {
  const ColorBandDetector detector(Library());
  try {
    detector.Detect(cv::Mat());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("empty image"), std::string::npos) << e.what();
  }
  try {
    detector.Detect(cv::Mat(48, 64, CV_8UC1, cv::Scalar(0)));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos) << e.what();
  }
  try {
    ReadImageForDetection("/nonexistent/frame.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/frame.png"), std::string::npos) << e.what();
  }
  // No marker is not an error.
  EXPECT_TRUE(detector.Detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(200, 200, 200))).empty());
  ColorBandDetectorOptions bad;
  bad.seed_min_ratio = 0.9;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_THROW(ColorBandDetector(Library(), bad), std::invalid_argument);
}

struct Scene {
  cv::Mat image;
  std::vector<std::vector<cv::Point2f>> truth;
  std::vector<int> ids;
};

Scene TwoMarkers() {
  const ColorBandMarkerLibrary library = Library();
  Scene s;
  const std::vector<ColorBandMarker> markers = {library.markers[0], library.markers[5]};
  std::vector<Eigen::Matrix3d> H = {
      testing_util::PlaneHomography(K(), FrontalRotation(Eigen::Vector3d(0.3, 0.4, 0.2)),
                                    Eigen::Vector3d(-0.12, -0.02, 0.7)),
      testing_util::PlaneHomography(K(), FrontalRotation(Eigen::Vector3d(-0.2, -0.5, -2.8)),
                                    Eigen::Vector3d(0.15, 0.08, 0.9))};
  s.image = testing_util::DrawBandMarkers(markers, H, cv::Size(640, 480), 3);
  for (size_t i = 0; i < markers.size(); ++i) {
    std::vector<cv::Point2f> t;
    for (const Eigen::Vector3d& c : markers[i].Corners())
      t.push_back(testing_util::Apply(H[i], c.x(), c.y()));
    s.truth.push_back(t);
    s.ids.push_back(markers[i].id);
  }
  return s;
}

void ExpectDetected(const ColorBandDetector& detector, const cv::Mat& image, const Scene& s,
                    double tolerance_px) {
  const std::vector<MarkerDetection> detections = detector.Detect(image);
  ASSERT_EQ(detections.size(), s.ids.size());
  for (size_t i = 0; i < s.ids.size(); ++i) {
    const MarkerDetection& d = detections[i];  // sorted by id
    EXPECT_EQ(d.id, s.ids[i]);
    EXPECT_EQ(d.family, "color_band");
    ASSERT_EQ(d.corners.size(), 12u);
    ASSERT_EQ(d.corners_marker.size(), 12u);
    for (size_t k = 0; k < 12; ++k)
      EXPECT_LT(cv::norm(d.corners[k] - s.truth[i][k]), tolerance_px) << "marker " << d.id << " corner " << k;
  }
}

TEST(ColorBandDetector, FindsSeveralMarkersWithOrderedSubPixelCorners) {
  const Scene s = TwoMarkers();
  const ColorBandDetector detector(Library());
  // The second marker is upside down (rolled by ~160 degrees): its colour order reads
  // backwards, and the corners must still come out in the marker's own order.
  ExpectDetected(detector, s.image, s, 0.25);
}

TEST(ColorBandDetector, InvariantToExposureAndWhiteBalance) {
  const Scene s = TwoMarkers();
  const ColorBandDetector detector(Library());
  for (const cv::Scalar& gain : {cv::Scalar(0.45, 0.45, 0.45), cv::Scalar(1.15 * 0.8, 0.8, 0.85 * 0.8),
                                 cv::Scalar(0.85 * 1.3, 1.3, 1.15 * 1.3)}) {
    cv::Mat image;
    cv::multiply(s.image, gain, image);
    ExpectDetected(detector, image, s, 0.35);
  }
}

// The thesis' whole-pixel corner search: coarser (the eigenvalue peak of a blurred L-corner sits
// inside the corner), kept as an option for comparison.
TEST(ColorBandDetector, ThesisMinEigenvalueRefinementIsPixelAccurate) {
  const Scene s = TwoMarkers();
  ColorBandDetectorOptions options;
  options.min_eigen_refinement = true;
  options.joint_refinement = false;
  ExpectDetected(ColorBandDetector(Library(), options), s.image, s, 1.5);
}

TEST(ColorBandDetector, IgnoresSingleColourPatches) {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(150, 150, 150));
  cv::rectangle(image, cv::Rect(100, 100, 20, 60), cv::Scalar(40, 40, 200), cv::FILLED);
  cv::rectangle(image, cv::Rect(140, 100, 20, 60), cv::Scalar(40, 40, 200), cv::FILLED);
  cv::circle(image, cv::Point(400, 300), 40, cv::Scalar(200, 70, 30), cv::FILLED);
  const ColorBandDetector detector(Library());
  EXPECT_TRUE(detector.Detect(image).empty());
  EXPECT_EQ(detector.FindBlobs(image).size(), 3u);
}

}  // namespace
}  // namespace freedog
