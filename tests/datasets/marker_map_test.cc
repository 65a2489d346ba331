// markers.yaml: a lossless round trip, one test per malformed input (file, line and field
// named), and markers.yaml / truth/markers.yaml inside a dataset.

#include "datasets/marker_map.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "datasets/dataset_compare.h"
#include "datasets/dataset_error.h"
#include "datasets/example_dataset.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class MarkerMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_marker_map_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  std::string Path(const std::string& name) const { return (root_ / name).string(); }
  std::string WriteText(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }

  fs::path root_;
};

bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Two coloured-band markers and two tags, with numbers that print with 17 digits (1/3, 0.1)
// and a quaternion a hair off unit, so that only an exact round trip reproduces them.
MarkerMap ExampleMap() {
  MarkerMap map;
  for (const auto& [id, order] : {std::pair<int, const char*>{0, "BBG"}, {4, "BRG"}}) {
    ColorBandMarker marker;
    marker.id = id;
    for (const char letter : std::string(order)) {
      ColorBand band;
      band.color = letter == 'R' ? BandColor::kRed : letter == 'G' ? BandColor::kGreen : BandColor::kBlue;
      band.width = 0.03 + id * 1e-3 / 3.0;
      band.height = 0.09;
      marker.bands.push_back(band);
    }
    marker.gap = 0.1 / 3.0;
    map.color_band_library.markers.push_back(marker);
  }
  map.apriltag_families = {"tag36h11", "tag25h9"};
  map.apriltag_size_m = 0.08 / 3.0;
  for (int i = 0; i < 3; ++i) {
    MapLandmark l;
    l.family = i == 2 ? "tag36h11" : "color_band";
    l.id = i == 1 ? 4 : i;
    l.T_w_m.translation = Eigen::Vector3d(1.0 / 3.0 + i, -0.1 * i, std::sqrt(2.0));
    l.T_w_m.rotation = Eigen::Quaterniond(std::cos(0.1 * (i + 1)), 0.0, 0.0, std::sin(0.1 * (i + 1)));
    l.T_w_m.rotation.w() += 1e-9;  // stored as read, not renormalised
    l.position_sigma_m = i == 0 ? 0.0 : 5e-4 / 3.0;
    l.rotation_sigma_rad = i == 0 ? 0.0 : 0.002;
    map.landmarks.push_back(l);
  }
  return map;
}

void ExpectSameMap(const MarkerMap& a, const MarkerMap& b) {
  EXPECT_EQ(ColorBandMarkerLibraryToYaml(a.color_band_library),
            ColorBandMarkerLibraryToYaml(b.color_band_library));
  ASSERT_EQ(a.color_band_library.markers.size(), b.color_band_library.markers.size());
  for (size_t i = 0; i < a.color_band_library.markers.size(); ++i) {
    const ColorBandMarker& x = a.color_band_library.markers[i];
    const ColorBandMarker& y = b.color_band_library.markers[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.ColorOrder(), y.ColorOrder());
    EXPECT_TRUE(BitEqual(x.gap, y.gap));
    ASSERT_EQ(x.bands.size(), y.bands.size());
    for (size_t k = 0; k < x.bands.size(); ++k) {
      EXPECT_TRUE(BitEqual(x.bands[k].width, y.bands[k].width));
      EXPECT_TRUE(BitEqual(x.bands[k].height, y.bands[k].height));
    }
  }
  EXPECT_EQ(a.apriltag_families, b.apriltag_families);
  EXPECT_TRUE(BitEqual(a.apriltag_size_m, b.apriltag_size_m));
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    const MapLandmark& x = a.landmarks[i];
    const MapLandmark& y = b.landmarks[i];
    EXPECT_EQ(x.family, y.family);
    EXPECT_EQ(x.id, y.id);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(BitEqual(x.T_w_m.translation[k], y.T_w_m.translation[k])) << i;
    for (int k = 0; k < 4; ++k)
      EXPECT_TRUE(BitEqual(x.T_w_m.rotation.coeffs()[k], y.T_w_m.rotation.coeffs()[k]));
    EXPECT_TRUE(BitEqual(x.position_sigma_m, y.position_sigma_m));
    EXPECT_TRUE(BitEqual(x.rotation_sigma_rad, y.rotation_sigma_rad));
  }
}

std::string ReadBytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), {});
}

TEST_F(MarkerMapTest, RoundTripIsBitExact) {
  const MarkerMap map = ExampleMap();
  WriteMarkerMapYaml(map, Path("markers.yaml"));
  const MarkerMap back = ReadMarkerMapYaml(Path("markers.yaml"));
  ExpectSameMap(map, back);
  ASSERT_NE(back.Find("color_band", 4), nullptr);
  EXPECT_EQ(back.Find("color_band", 2), nullptr);
  // Writing what was read gives the same text.
  WriteMarkerMapYaml(back, Path("again.yaml"));
  EXPECT_EQ(ReadBytes(Path("markers.yaml")), ReadBytes(Path("again.yaml")));
}

TEST_F(MarkerMapTest, EmptyMapAndLibraryOnlyRoundTrip) {
  WriteMarkerMapYaml(MarkerMap{}, Path("empty.yaml"));
  const MarkerMap empty = ReadMarkerMapYaml(Path("empty.yaml"));
  EXPECT_TRUE(empty.color_band_library.markers.empty());
  EXPECT_TRUE(empty.landmarks.empty());

  MarkerMap library_only = ExampleMap();
  library_only.landmarks.clear();
  library_only.apriltag_families.clear();
  library_only.apriltag_size_m = 0.0;
  WriteMarkerMapYaml(library_only, Path("library.yaml"));
  ExpectSameMap(library_only, ReadMarkerMapYaml(Path("library.yaml")));
}

// The valid file the malformed cases edit; line numbers are 1-based as in the messages.
constexpr const char* kValid =
    "color_band_library:\n"                                                                            // 1
    "  markers:\n"                                                                                     // 2
    "    - {id: 0, colors: BBG, band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]], gap: 0.03}\n"  // 3
    "    - {id: 1, colors: BBR, band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]], gap: 0.03}\n"  // 4
    "apriltag_families: [tag36h11]\n"                                                                  // 5
    "apriltag_size_m: 0.08\n"                                                                          // 6
    "landmarks:\n"                                                                                     // 7
    "  - family: color_band\n"                                                                         // 8
    "    id: 0\n"                                                                                      // 9
    "    T_w_m: {translation: [1, 2, 0.1], rotation: [1, 0, 0, 0]}\n"                                  // 10
    "    position_sigma_m: 0.0005\n"                                                                   // 11
    "    rotation_sigma_rad: 0.002\n"                                                                  // 12
    "  - family: color_band\n"                                                                         // 13
    "    id: 1\n"                                                                                      // 14
    "    T_w_m: {translation: [3, 2, 0.1], rotation: [0, 0, 0, 1]}\n";                                 // 15

std::string ReplaceLine(const std::string& text, int line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? replacement : l) + "\n";
  return out;
}

void ExpectError(const std::string& path, int line, const std::string& field, const std::string& what) {
  try {
    ReadMarkerMapYaml(path, "markers.yaml");
    ADD_FAILURE() << "accepted: " << what;
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "markers.yaml") << what << ": " << e.what();
    EXPECT_EQ(e.line(), line) << what << ": " << e.what();
    EXPECT_EQ(e.field(), field) << what << ": " << e.what();
  }
}

TEST_F(MarkerMapTest, ValidFileReads) {
  const MarkerMap map = ReadMarkerMapYaml(WriteText("ok.yaml", kValid));
  EXPECT_EQ(map.color_band_library.markers.size(), 2u);
  ASSERT_EQ(map.landmarks.size(), 2u);
  EXPECT_EQ(map.landmarks[1].position_sigma_m, 0.0);  // absent sigma: exact
  EXPECT_EQ(map.landmarks[0].rotation_sigma_rad, 0.002);
}

TEST_F(MarkerMapTest, MalformedInputNamesLineAndField) {
  struct Case {
    int line;
    std::string replacement;
    int error_line;
    std::string field;
  };
  const std::vector<Case> cases = {
      {6, "apriltag_size: 0.08", 6, "apriltag_size"},                           // unknown key
      {11, "    position_sigma: 0.0005", 11, "landmarks[0].position_sigma"},    // unknown key
      {9, "    id: [0]", 9, "landmarks[0].id"},                                 // wrong type
      {9, "    id: zero", 9, "landmarks[0].id"},                                // not a number
      {8, "  - family: {a: 1}", 8, "landmarks[0].family"},                      // wrong type
      {11, "    position_sigma_m: .nan", 11, "landmarks[0].position_sigma_m"},  // non-finite
      {10, "    T_w_m: {translation: [1, inf, 0.1], rotation: [1, 0, 0, 0]}", 10,
       "landmarks[0].T_w_m.translation"},
      {10, "    T_w_m: {translation: [1, 2, 0.1], rotation: [1, 0, 0, 0.1]}", 10,
       "landmarks[0].T_w_m.rotation"},
      {10, "    T_w_m: {translation: [1, 2], rotation: [1, 0, 0, 0]}", 10, "landmarks[0].T_w_m.translation"},
      {10, "    T_w_m: {translation: [1, 2, 0.1]}", 10, "landmarks[0].T_w_m.rotation"},  // missing key
      {11, "    position_sigma_m: -0.0005", 11, "landmarks[0].position_sigma_m"},        // negative sigma
      {12, "    rotation_sigma_rad: -1e-3", 12, "landmarks[0].rotation_sigma_rad"},      // negative sigma
      {14, "    id: 0", 14, "landmarks[1].id"},                                          // duplicate
      {14, "    id: 7", 14, "landmarks[1].id"},                                          // not in the library
      {13, "  - family: tag16h5", 13, "landmarks[1].family"},                            // unknown family
      {6, "", 5, "apriltag_size_m"},                                                     // families, no size
      {6, "apriltag_size_m: 0", 6, "apriltag_size_m"},
      {5, "apriltag_families: tag36h11", 5, "apriltag_families"},
      {4, "    - {id: 1, colors: BBX, band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]], gap: 0.03}", 4,
       "color_band_library.markers[1].colors"},
      {4, "    - {id: 1, colors: GBB, band_sizes: [[0.03, 0.09], [0.03, 0.09], [0.03, 0.09]], gap: 0.03}", 3,
       "color_band_library.markers"},  // the reverse of marker 0's order: an invalid library
      {4, "    - {id: 1, colours: BBR}", 4, "color_band_library.markers[1].colours"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string path =
        WriteText("bad" + std::to_string(i) + ".yaml", ReplaceLine(kValid, c.line, c.replacement));
    ExpectError(path, c.error_line, c.field, "case " + std::to_string(i) + " '" + c.replacement + "'");
  }
}

TEST_F(MarkerMapTest, WriterRefusesAnInvalidMap) {
  MarkerMap map = ExampleMap();
  map.landmarks[1].position_sigma_m = -1.0;
  EXPECT_THROW(WriteMarkerMapYaml(map, Path("x.yaml")), DatasetError);
  map = ExampleMap();
  map.landmarks.push_back(map.landmarks[0]);
  EXPECT_THROW(WriteMarkerMapYaml(map, Path("x.yaml")), DatasetError);
  map = ExampleMap();
  map.apriltag_size_m = 0.0;
  EXPECT_THROW(WriteMarkerMapYaml(map, Path("x.yaml")), DatasetError);
  EXPECT_FALSE(fs::exists(Path("x.yaml")));
}

TEST_F(MarkerMapTest, DatasetCarriesMarkersAndTrueMarkers) {
  Dataset dataset = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 7);
  dataset.markers = ExampleMap();
  MarkerMap truth = ExampleMap();
  for (MapLandmark& l : truth.landmarks) {
    l.T_w_m.translation.x() += 1e-4;
    l.position_sigma_m = l.rotation_sigma_rad = 0.0;
  }
  dataset.truth.markers = truth;
  const fs::path dir = root_ / "ds";
  WriteDataset(dataset, dir.string());
  ASSERT_TRUE(fs::exists(dir / "markers.yaml"));
  ASSERT_TRUE(fs::exists(dir / "truth" / "markers.yaml"));
  const Dataset read = ReadDataset(dir.string());
  const std::vector<std::string> differences = CompareDatasets(dataset, read);
  EXPECT_TRUE(differences.empty()) << differences.front();
  ASSERT_TRUE(read.markers && read.truth.markers);
  ExpectSameMap(*dataset.markers, *read.markers);
  ExpectSameMap(truth, *read.truth.markers);

  // The comparator sees a changed landmark.
  Dataset changed = read;
  changed.truth.markers->landmarks[2].T_w_m.translation.z() += 1e-12;
  EXPECT_FALSE(CompareDatasets(read, changed).empty());

  // Without truth the estimator's view has the map but not the true poses.
  ReadOptions no_truth;
  no_truth.read_truth = false;
  const Dataset blind = ReadDataset(dir.string(), no_truth);
  EXPECT_TRUE(blind.markers.has_value());
  EXPECT_FALSE(blind.truth.markers.has_value());

  // Only truth/markers.yaml: truth is not empty.
  DatasetTruth only_markers;
  only_markers.markers = truth;
  EXPECT_FALSE(only_markers.empty());

  // A malformed markers.yaml inside a dataset is reported with the dataset-relative name.
  std::ofstream(dir / "truth" / "markers.yaml") << "landmarks: 3\n";
  try {
    ReadDataset(dir.string());
    ADD_FAILURE() << "accepted a malformed truth/markers.yaml";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "truth/markers.yaml") << e.what();
    EXPECT_EQ(e.line(), 1) << e.what();
    EXPECT_EQ(e.field(), "landmarks") << e.what();
  }
}

}  // namespace
}  // namespace freedog
