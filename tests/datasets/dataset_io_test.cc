// Dataset writer/reader: lossless round trip, one test per malformed input, atomic writes.

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "datasets/dataset.h"
#include "datasets/dataset_compare.h"
#include "datasets/example_dataset.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

// Each test gets its own empty folder under the system temp folder, removed afterwards.
class DatasetIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_dataset_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A short example (0.2 s: 21 joint rows, 5 frames) written to root_/name.
  fs::path WriteExample(const std::string& name = "ds") {
    const fs::path dir = root_ / name;
    WriteDataset(Example(), dir.string());
    return dir;
  }
  static Dataset Example() { return MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 7); }

  fs::path root_;
};

// --- helpers ---------------------------------------------------------------------------

// Every field of every sample compared bit for bit, through the library's comparator
// (which freedog-inspect uses too); a failure lists the first differences.
void ExpectSameDataset(const Dataset& a, const Dataset& b) {
  const std::vector<std::string> differences = CompareDatasets(a, b);
  std::string listing;
  for (const std::string& line : differences) listing += "\n  " + line;
  EXPECT_TRUE(differences.empty()) << "datasets differ:" << listing;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), {});
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::vector<std::string> lines;
  std::ifstream stream(path);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

void WriteLines(const fs::path& path, const std::vector<std::string>& lines) {
  std::ofstream stream(path, std::ios::binary);
  for (const std::string& line : lines) stream << line << "\n";
}

// Replaces comma-separated field `column` (0-based) of 1-based line `line`.
void SetCsvField(const fs::path& path, int line, int column, const std::string& value) {
  std::vector<std::string> lines = ReadLines(path);
  std::vector<std::string> fields;
  std::stringstream row(lines.at(line - 1));
  for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
  fields.at(column) = value;
  std::string joined;
  for (size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
  lines[line - 1] = joined;
  WriteLines(path, lines);
}

std::string CsvField(const fs::path& path, int line, int column) {
  std::stringstream row(ReadLines(path).at(line - 1));
  std::string f;
  for (int i = 0; i <= column; ++i) std::getline(row, f, ',');
  return f;
}

// Reads `dir`, expects a DatasetError at file/line/field, and that the output was not
// assigned (all-or-nothing).
void ExpectReadError(const fs::path& dir, const std::string& file, int line, const std::string& field) {
  Dataset out;
  out.info.robot = "untouched";
  try {
    out = ReadDataset(dir.string());
    ADD_FAILURE() << "ReadDataset accepted a malformed dataset";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    // The message alone must be enough for a user to find the problem.
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
  EXPECT_EQ(out.info.robot, "untouched");
  EXPECT_TRUE(out.joints.empty());
}

// --- round trip ------------------------------------------------------------------------

TEST_F(DatasetIoTest, RoundTripIsLosslessWithAllOptionalColumns) {
  const Dataset original = Example();
  // The example must actually exercise every optional part, or the test proves little.
  ASSERT_GT(original.joints.front().dq.size(), 0);
  ASSERT_GT(original.joints.front().tau.size(), 0);
  ASSERT_TRUE(original.imu.front().orientation.has_value());
  ASSERT_FALSE(original.frames.empty());
  ASSERT_FALSE(original.truth.empty());

  const fs::path dir = root_ / "full";
  WriteDataset(original, dir.string());
  ReadOptions options;
  options.load_images = true;
  const Dataset read = ReadDataset(dir.string(), options);
  ExpectSameDataset(original, read);

  // PNG is lossless: every pixel identical.
  ASSERT_EQ(read.frame_images.size(), original.frame_images.size());
  for (size_t i = 0; i < read.frame_images.size(); ++i) {
    const cv::Mat& a = original.frame_images[i].pixels;
    const cv::Mat& b = read.frame_images[i].pixels;
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.type(), b.type());
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << read.frames[i].file;
  }

  // Writing what was read copies the PNGs: byte-identical files, same CSV text.
  const fs::path again = root_ / "again";
  WriteDataset(read, again.string());
  for (const CameraFrame& frame : read.frames) {
    EXPECT_EQ(ReadBytes(dir / "cam0" / frame.file), ReadBytes(again / "cam0" / frame.file));
  }
  for (const char* file :
       {"dataset.yaml", "calibration.yaml", "joints.csv", "imu.csv", "feet.csv", "mocap.csv",
        "cam0/frames.csv", "truth/body.csv", "truth/contacts.csv", "truth/calibration.yaml"}) {
    EXPECT_EQ(ReadBytes(dir / file), ReadBytes(again / file)) << file;
  }
}

TEST_F(DatasetIoTest, RoundTripIsLosslessWithoutOptionalParts) {
  // A camera-less, truth-less biped with q only and IMU without orientation.
  Dataset original = MakeExampleDataset({"l_hip", "l_knee", "r_hip", "r_knee"}, {"l", "r"}, 0.1, 3);
  for (JointSample& s : original.joints) {
    s.dq.resize(0);
    s.tau.resize(0);
  }
  for (ImuSample& s : original.imu) s.orientation.reset();
  original.frames.clear();
  original.frame_images.clear();
  original.calibration.camera.reset();
  original.calibration.T_b_c.reset();
  original.calibration.td_s.reset();
  original.truth = DatasetTruth();
  original.mocap.clear();

  const fs::path dir = root_ / "minimal";
  WriteDataset(original, dir.string());
  EXPECT_FALSE(fs::exists(dir / "cam0"));  // nothing written for absent parts
  EXPECT_FALSE(fs::exists(dir / "truth"));
  EXPECT_FALSE(fs::exists(dir / "mocap.csv"));
  const Dataset read = ReadDataset(dir.string());
  ExpectSameDataset(original, read);
  EXPECT_EQ(read.joints.front().dq.size(), 0);
  EXPECT_FALSE(read.imu.front().orientation.has_value());
  EXPECT_FALSE(read.calibration.camera.has_value());
}

TEST_F(DatasetIoTest, RoundTripWithDqButNoTau) {
  Dataset original = Example();
  for (JointSample& s : original.joints) s.tau.resize(0);
  const fs::path dir = root_ / "dq_only";
  WriteDataset(original, dir.string());
  ExpectSameDataset(original, ReadDataset(dir.string()));
}

// truth/robot.urdf (the simulated robot's description) is kept byte for byte, and a dataset
// whose only truth it is still has a truth/ folder.
TEST_F(DatasetIoTest, RoundTripOfTheTruthRobotDescription) {
  Dataset original = Example();
  original.truth.robot_urdf =
      "<?xml version=\"1.0\"?>\n<!-- varied -->\n<robot name=\"example\">\n  <link "
      "name=\"body\"/>\n</robot>\n";
  const fs::path dir = root_ / "robot_urdf";
  WriteDataset(original, dir.string());
  EXPECT_EQ(ReadBytes(dir / "truth" / "robot.urdf"), original.truth.robot_urdf);
  const Dataset read = ReadDataset(dir.string());
  EXPECT_EQ(read.truth.robot_urdf, original.truth.robot_urdf);
  ExpectSameDataset(original, read);
  // The comparator notices a different description.
  Dataset other = read;
  other.truth.robot_urdf += " ";
  EXPECT_EQ(CompareDatasets(original, other).size(), 1u);

  Dataset only_urdf = Example();
  only_urdf.truth = DatasetTruth();
  only_urdf.truth.robot_urdf = original.truth.robot_urdf;
  WriteDataset(only_urdf, (root_ / "only_urdf").string());
  EXPECT_EQ(ReadDataset((root_ / "only_urdf").string()).truth.robot_urdf, original.truth.robot_urdf);
  // Not read when truth is hidden from an estimator.
  ReadOptions no_truth;
  no_truth.read_truth = false;
  EXPECT_TRUE(ReadDataset(dir.string(), no_truth).truth.robot_urdf.empty());
  // An empty file is an error, not an absent robot.
  { std::ofstream(dir / "truth" / "robot.urdf", std::ios::trunc); }
  EXPECT_THROW(ReadDataset(dir.string()), DatasetError);
}

TEST_F(DatasetIoTest, OnlyRequiredFilesIsAValidDataset) {
  // dataset.yaml and joints.csv are the only required files.
  const fs::path dir = WriteExample();
  for (const char* optional : {"calibration.yaml", "imu.csv", "feet.csv", "mocap.csv"}) {
    fs::remove(dir / optional);
  }
  fs::remove_all(dir / "cam0");
  fs::remove_all(dir / "truth");
  const Dataset read = ReadDataset(dir.string());
  EXPECT_EQ(read.joints.size(), 21u);  // 0.2 s at 100 Hz, both ends included
  EXPECT_TRUE(read.imu.empty());
  EXPECT_TRUE(read.foot_names.empty());
}

// --- malformed input: one test per case -----------------------------------------------

TEST_F(DatasetIoTest, WrongHeaderNamesTheColumn) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "imu.csv", 1, 3, "wq");
  ExpectReadError(dir, "imu.csv", 1, "wq");
}

TEST_F(DatasetIoTest, UnknownJointColumnIsRejected) {
  const fs::path dir = WriteExample();
  const std::vector<std::string> lines = ReadLines(dir / "feet.csv");
  std::vector<std::string> changed;
  for (size_t i = 0; i < lines.size(); ++i) changed.push_back(lines[i] + (i ? ",1" : ",extra"));
  WriteLines(dir / "feet.csv", changed);
  ExpectReadError(dir, "feet.csv", 1, "extra");
}

TEST_F(DatasetIoTest, DqColumnsInconsistentWithQColumnsAreRejected) {
  const fs::path dir = WriteExample();
  // Column 1 + 12 + 1 is dq_fl_hy; renaming it breaks the q_/dq_ correspondence.
  SetCsvField(dir / "joints.csv", 1, 14, "dq_fl_xx");
  ExpectReadError(dir, "joints.csv", 1, "dq_fl_xx");
}

TEST_F(DatasetIoTest, MissingHeaderIsReported) {
  const fs::path dir = WriteExample();
  std::vector<std::string> lines = ReadLines(dir / "imu.csv");
  const std::string first_stamp = CsvField(dir / "imu.csv", 2, 0);
  lines.erase(lines.begin());
  WriteLines(dir / "imu.csv", lines);
  // The first data row is taken as the header and its first field is not t_ns.
  ExpectReadError(dir, "imu.csv", 1, first_stamp);
}

TEST_F(DatasetIoTest, MissingTimeColumnIsReported) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "mocap.csv", 1, 0, "time");
  ExpectReadError(dir, "mocap.csv", 1, "time");
}

TEST_F(DatasetIoTest, WrongColumnCountNamesTheLine) {
  const fs::path dir = WriteExample();
  std::vector<std::string> lines = ReadLines(dir / "joints.csv");
  lines[2] = lines[2].substr(0, lines[2].rfind(','));  // line 3 loses its last field
  WriteLines(dir / "joints.csv", lines);
  ExpectReadError(dir, "joints.csv", 3, "");
}

TEST_F(DatasetIoTest, NonNumericValueNamesLineAndColumn) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "feet.csv", 2, 2, "abc");
  ExpectReadError(dir, "feet.csv", 2, "f_fr");
}

TEST_F(DatasetIoTest, NanValueIsRejected) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "imu.csv", 4, 4, "nan");
  ExpectReadError(dir, "imu.csv", 4, "ax");
}

TEST_F(DatasetIoTest, InfValueIsRejected) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "mocap.csv", 5, 4, "-inf");
  ExpectReadError(dir, "mocap.csv", 5, "pz");
}

TEST_F(DatasetIoTest, NonIncreasingTimestampIsRejected) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "joints.csv", 4, 0, CsvField(dir / "joints.csv", 3, 0));
  ExpectReadError(dir, "joints.csv", 4, "t_ns");
}

TEST_F(DatasetIoTest, MocapRepeatedStampOfOneObjectIsRejected) {
  const fs::path dir = WriteExample();
  // Lines 2 and 3 are body and board at the same stamp (allowed); line 4 is body at the
  // next stamp: giving it the previous stamp repeats body's.
  ASSERT_EQ(CsvField(dir / "mocap.csv", 2, 0), CsvField(dir / "mocap.csv", 3, 0));
  SetCsvField(dir / "mocap.csv", 4, 0, CsvField(dir / "mocap.csv", 2, 0));
  SetCsvField(dir / "mocap.csv", 5, 0, CsvField(dir / "mocap.csv", 2, 0));
  ExpectReadError(dir, "mocap.csv", 4, "t_ns");
}

TEST_F(DatasetIoTest, MissingImageIsReported) {
  const fs::path dir = WriteExample();
  fs::remove(dir / "cam0" / "000002.png");
  ExpectReadError(dir, "cam0/frames.csv", 4, "file");  // frame 2 is on line 4
}

TEST_F(DatasetIoTest, UnknownFormatIsRejected) {
  const fs::path dir = WriteExample();
  std::vector<std::string> lines = ReadLines(dir / "dataset.yaml");
  ASSERT_EQ(lines[0].rfind("format:", 0), 0u);  // the writer puts format first
  lines[0] = "format: rosbag";
  WriteLines(dir / "dataset.yaml", lines);
  ExpectReadError(dir, "dataset.yaml", 1, "format");
}

TEST_F(DatasetIoTest, UnknownVersionIsRejected) {
  const fs::path dir = WriteExample();
  std::vector<std::string> lines = ReadLines(dir / "dataset.yaml");
  ASSERT_EQ(lines[1].rfind("version:", 0), 0u);
  lines[1] = "version: 2";
  WriteLines(dir / "dataset.yaml", lines);
  ExpectReadError(dir, "dataset.yaml", 2, "version");
}

TEST_F(DatasetIoTest, MissingRequiredFileIsReported) {
  const fs::path dir = WriteExample();
  fs::remove(dir / "joints.csv");
  ExpectReadError(dir, "joints.csv", 0, "");  // line 0: the whole file
  fs::remove(dir / "dataset.yaml");
  ExpectReadError(dir, "dataset.yaml", 0, "");
}

TEST_F(DatasetIoTest, MalformedCalibrationIsReported) {
  const fs::path dir = WriteExample();
  std::vector<std::string> lines = ReadLines(dir / "calibration.yaml");
  int td_line = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find("td_s:") != std::string::npos) {
      lines[i] = "  td_s: fast";
      td_line = static_cast<int>(i) + 1;
    }
  }
  ASSERT_GT(td_line, 0);
  WriteLines(dir / "calibration.yaml", lines);
  ExpectReadError(dir, "calibration.yaml", td_line, "camera.td_s");
}

TEST_F(DatasetIoTest, BadContactFlagInTruthIsReported) {
  const fs::path dir = WriteExample();
  SetCsvField(dir / "truth/contacts.csv", 3, 2, "2");
  ExpectReadError(dir, "truth/contacts.csv", 3, "c_fr");
}

// --- atomic writes ---------------------------------------------------------------------

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

TEST_F(DatasetIoTest, WriteRefusesNonEmptyFolderAndLeavesItUntouched) {
  const fs::path dir = root_ / "existing";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "precious";
  EXPECT_THROW(WriteDataset(Example(), dir.string()), DatasetError);
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"keep.txt"});
  EXPECT_EQ(ReadBytes(dir / "keep.txt"), "precious");
  EXPECT_EQ(Entries(root_), std::vector<std::string>{"existing"});  // no temp folder left
}

TEST_F(DatasetIoTest, OverwriteReplacesFolder) {
  const fs::path dir = root_ / "existing";
  fs::create_directories(dir);
  std::ofstream(dir / "old.txt") << "old";
  WriteOptions options;
  options.overwrite = true;
  WriteDataset(Example(), dir.string(), options);
  EXPECT_FALSE(fs::exists(dir / "old.txt"));  // replaced, not merged
  EXPECT_EQ(ReadDataset(dir.string()).joints.size(), 21u);
  EXPECT_EQ(Entries(root_), std::vector<std::string>{"existing"});
}

TEST_F(DatasetIoTest, FailedWriteLeavesNothingBehind) {
  Dataset bad = Example();
  bad.imu[5].t_ns = bad.imu[4].t_ns;  // caught when the writer verifies the temp folder
  const fs::path dir = root_ / "new" / "nested" / "ds";
  try {
    WriteDataset(bad, dir.string());
    FAIL() << "a dataset with a repeated IMU stamp must not be written";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "imu.csv");
    EXPECT_EQ(e.line(), 7);  // sample 5 is on line 7 (header is line 1)
  }
  // Neither the folder, nor its parents created for it, nor a temp folder remain.
  EXPECT_TRUE(Entries(root_).empty());

  Dataset no_pixels = Example();
  no_pixels.frame_images[1] = FrameImage();
  EXPECT_THROW(WriteDataset(no_pixels, (root_ / "ds").string()), DatasetError);
  EXPECT_TRUE(Entries(root_).empty());
}

TEST_F(DatasetIoTest, OptionsAreValidByDefault) {
  std::string error;
  EXPECT_TRUE(ReadOptions().IsValid(&error)) << error;
  EXPECT_TRUE(WriteOptions().IsValid(&error)) << error;
  ReadOptions bad;
  bad.quaternion_norm_tolerance = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
}

// The optional sigma map (freedog-calibrate all) round-trips and refuses a negative 1σ by name.
TEST_F(DatasetIoTest, CalibrationSigmaRoundTripsAndANegativeOneIsRefused) {
  Calibration c = Example().calibration;
  c.sigma = {{"fx", 0.41}, {"T_b_c_rx", 4.1e-4}, {"td_s", 3.0e-4}};
  const std::string path = (root_ / "calibration.yaml").string();
  WriteCalibrationYaml(c, path);
  const Calibration back = ReadCalibrationYaml(path, "calibration.yaml");
  EXPECT_EQ(back.sigma, c.sigma);
  EXPECT_EQ(back.noise, c.noise);
  c.sigma["fy"] = -1.0;
  WriteCalibrationYaml(c, path);
  try {
    ReadCalibrationYaml(path, "calibration.yaml");
    FAIL() << "expected a refusal";
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma.fy"), std::string::npos) << e.what();
  }
}

TEST(CalibrationTest, CameraTimeOffsetSign) {
  // A camera whose stamps are 60 ms later than the exposure has td = -60 ms: the image
  // stamped at 1 s was taken at 0.94 s (t_true = t_stamp + td).
  EXPECT_EQ(CameraTrueTimeNs(1000000000, -0.060), 940000000);
  EXPECT_EQ(CameraTrueTimeNs(1000000000, 0.0), 1000000000);
}

TEST_F(DatasetIoTest, CopyingANonPngImageIsRefused) {
  Dataset d = Example();
  const fs::path fake = root_ / "fake.png";
  std::ofstream(fake) << "\xff\xd8 not a png";
  d.frame_images[0] = FrameImage();
  d.frame_images[0].source_png = fake.string();
  EXPECT_THROW(WriteDataset(d, (root_ / "ds").string()), DatasetError);
  EXPECT_FALSE(fs::exists(root_ / "ds"));  // the frame problem leaves no folder
}

}  // namespace
}  // namespace freedog
