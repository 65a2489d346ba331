// cam0/frames.csv's optional t_arrival_ns column: rows in arrival order, re-delivered old
// frames with their old stamp (§5.2.3), lossless round trip, validation and replay order.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "datasets/dataset_compare.h"
#include "datasets/example_dataset.h"
#include "datasets/replay.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class CameraArrivalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_camera_arrival_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // The example's 5 frames received 7 ms after their stamp, then frame 1 handed over again
  // (old stamp, old file) 3 ms after the last fresh one.
  static Dataset WithRedelivery() {
    Dataset d = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 7);
    for (CameraFrame& f : d.frames) f.t_arrival_ns = f.t_ns + 7000000;
    CameraFrame stale = d.frames[1];
    stale.t_arrival_ns = *d.frames.back().t_arrival_ns + 3000000;
    d.frames.push_back(stale);
    d.frame_images.push_back(d.frame_images[1]);
    return d;
  }

  fs::path root_;
};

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

void ExpectReadError(const fs::path& dir, int line, const std::string& field) {
  try {
    ReadDataset(dir.string());
    ADD_FAILURE() << "ReadDataset accepted a malformed frames.csv";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "cam0/frames.csv") << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST_F(CameraArrivalTest, RoundTripKeepsArrivalOrderAndRedeliveredFrames) {
  const Dataset original = WithRedelivery();
  const fs::path dir = root_ / "ds";
  WriteDataset(original, dir.string());
  const std::vector<std::string> lines = ReadLines(dir / "cam0" / "frames.csv");
  ASSERT_EQ(lines.size(), original.frames.size() + 1);
  EXPECT_EQ(lines[0], "t_ns,file,t_arrival_ns");

  const Dataset read = ReadDataset(dir.string());
  EXPECT_TRUE(CompareDatasets(original, read).empty());
  ASSERT_EQ(read.frames.size(), original.frames.size());
  for (size_t i = 0; i < read.frames.size(); ++i) {
    EXPECT_EQ(read.frames[i].t_ns, original.frames[i].t_ns);
    EXPECT_EQ(read.frames[i].file, original.frames[i].file);
    ASSERT_TRUE(read.frames[i].t_arrival_ns.has_value());
    EXPECT_EQ(*read.frames[i].t_arrival_ns, *original.frames[i].t_arrival_ns);
  }
  // The re-delivered row goes backwards in stamp and names the original image.
  EXPECT_LT(read.frames.back().t_ns, read.frames[read.frames.size() - 2].t_ns);
  EXPECT_EQ(read.frames.back().file, read.frames[1].file);

  // Written again from what was read: the same text.
  WriteDataset(read, (root_ / "again").string());
  EXPECT_EQ(ReadLines(root_ / "again" / "cam0" / "frames.csv"), lines);
}

TEST_F(CameraArrivalTest, WithoutTheColumnNothingChanges) {
  Dataset d = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 7);
  WriteDataset(d, (root_ / "ds").string());
  EXPECT_EQ(ReadLines(root_ / "ds" / "cam0" / "frames.csv").at(0), "t_ns,file");
  const Dataset read = ReadDataset((root_ / "ds").string());
  for (const CameraFrame& f : read.frames) EXPECT_FALSE(f.t_arrival_ns.has_value());
}

TEST_F(CameraArrivalTest, ArrivalTimesMustIncrease) {
  const fs::path dir = root_ / "ds";
  WriteDataset(WithRedelivery(), dir.string());
  std::vector<std::string> lines = ReadLines(dir / "cam0" / "frames.csv");
  // Line 4 (frame 2) arrives at the time of line 3.
  const std::string arrival3 = lines[2].substr(lines[2].rfind(',') + 1);
  lines[3] = lines[3].substr(0, lines[3].rfind(',') + 1) + arrival3;
  WriteLines(dir / "cam0" / "frames.csv", lines);
  ExpectReadError(dir, 4, "t_arrival_ns");
}

TEST_F(CameraArrivalTest, ARedeliveredFrameKeepsItsStamp) {
  const fs::path dir = root_ / "ds";
  WriteDataset(WithRedelivery(), dir.string());
  std::vector<std::string> lines = ReadLines(dir / "cam0" / "frames.csv");
  // The last row re-delivers frame 1 but claims another stamp.
  lines.back() = "123" + lines.back().substr(lines.back().find(','));
  WriteLines(dir / "cam0" / "frames.csv", lines);
  ExpectReadError(dir, static_cast<int>(lines.size()), "t_ns");
}

TEST_F(CameraArrivalTest, WithoutArrivalTimesStampsStillIncreaseAndFilesAreUnique) {
  const fs::path dir = root_ / "ds";
  WriteDataset(MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 7), dir.string());
  std::vector<std::string> lines = ReadLines(dir / "cam0" / "frames.csv");
  lines.push_back(lines[2]);  // frame 1 again, without an arrival time
  WriteLines(dir / "cam0" / "frames.csv", lines);
  ExpectReadError(dir, static_cast<int>(lines.size()), "t_ns");
}

TEST_F(CameraArrivalTest, WriterRefusesArrivalTimesOnSomeFramesOnly) {
  Dataset d = WithRedelivery();
  d.frames[2].t_arrival_ns.reset();
  try {
    WriteDataset(d, (root_ / "ds").string());
    ADD_FAILURE() << "WriteDataset accepted a partial t_arrival_ns column";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "cam0/frames.csv") << e.what();
    EXPECT_EQ(e.field(), "t_arrival_ns") << e.what();
  }
  EXPECT_FALSE(fs::exists(root_ / "ds"));
}

TEST_F(CameraArrivalTest, ReplayDeliversFramesWhenTheyArrive) {
  const Dataset d = WithRedelivery();
  DatasetReplay replay(d);
  Measurement m;
  int64_t last = INT64_MIN;
  std::vector<const CameraFrame*> frames;
  while (replay.Next(&m)) {
    EXPECT_GE(ReplayTime(m), last);
    last = ReplayTime(m);
    if (const auto* f = std::get_if<const CameraFrame*>(&m)) {
      frames.push_back(*f);
      // A frame arrives after its stamp here, so the replay shows it late.
      EXPECT_EQ(ReplayTime(m), *(*f)->t_arrival_ns);
      EXPECT_EQ(MeasurementTime(m), (*f)->t_ns);
    }
  }
  ASSERT_EQ(frames.size(), d.frames.size());
  // File (arrival) order, the old frame last, once per delivery.
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i], &d.frames[i]);
}

}  // namespace
}  // namespace freedog
