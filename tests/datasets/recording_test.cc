// Recordings (datasets/recording.h): segments written as samples come, read back joined to
// exactly what went in; what a kill leaves (a writer's temporary folder) is ignored; a
// corrupt segment is an error naming it; an existing recording is never overwritten.
#include "datasets/recording.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "datasets/dataset_error.h"
#include "datasets/example_dataset.h"
#include "datasets/replay.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_recording_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // The example's 2 s of samples, as an online process receives them (replay order).
  static Dataset Example() {
    Dataset d = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 2.0, 3);
    d.frames.clear();
    d.frame_images.clear();
    d.truth = DatasetTruth();
    return d;
  }
  static void Record(const Dataset& d, RecordingWriter* writer) {
    DatasetReplay replay(d);
    Measurement m;
    while (replay.Next(&m)) {
      std::visit(
          [&](const auto* s) {
            using T = std::decay_t<decltype(*s)>;
            if constexpr (!std::is_same_v<T, CameraFrame>) writer->Add(*s);
          },
          m);
    }
  }

  fs::path root_;
};

TEST_F(RecordingTest, SegmentsReadBackJoinedToWhatWentIn) {
  const Dataset d = Example();
  {
    RecordingWriter writer(root_.string(), d, 0.5);
    Record(d, &writer);
    writer.Finish();
    // 2 s in 0.5-s segments, and the samples at the end of the 2 s (the example's last stamps)
    // in a fifth.
    EXPECT_EQ(writer.segments_written(), 5u);
    EXPECT_EQ(writer.segments_failed(), 0u);
  }
  ASSERT_TRUE(IsRecording(root_.string()));
  const Dataset back = ReadRecording(root_.string());
  EXPECT_EQ(back.joints.size(), d.joints.size());
  EXPECT_EQ(back.imu.size(), d.imu.size());
  EXPECT_EQ(back.feet.size(), d.feet.size());
  EXPECT_EQ(back.mocap.size(), d.mocap.size());
  for (size_t i = 0; i < d.joints.size(); ++i) {
    ASSERT_EQ(back.joints[i].t_ns, d.joints[i].t_ns);
    ASSERT_EQ(back.joints[i].q, d.joints[i].q);  // the writer's digits round-trip exactly
  }
  for (size_t i = 0; i < d.imu.size(); ++i) ASSERT_EQ(back.imu[i].accel, d.imu[i].accel);
  EXPECT_EQ(back.joint_names, d.joint_names);
  EXPECT_EQ(back.calibration.T_b_i.has_value(), d.calibration.T_b_i.has_value());
}

TEST_F(RecordingTest, WhatAKillLeavesIsIgnoredAndACorruptSegmentNamed) {
  const Dataset d = Example();
  {
    RecordingWriter writer(root_.string(), d, 0.5);
    Record(d, &writer);
  }  // the destructor closes the last segment
  // A kill during a segment's write leaves its temporary sibling; a stray file is not a segment.
  fs::create_directories(root_ / "segment_000005.tmp-123");
  std::ofstream(root_ / "notes.txt") << "x";
  EXPECT_EQ(RecordingSegments(root_.string()).size(), 5u);
  EXPECT_EQ(ReadRecording(root_.string()).joints.size(), d.joints.size());
  // A segment cut short (a disk that filled): an error naming the segment and the file.
  fs::resize_file(root_ / "segment_000002" / "imu.csv", 100);
  try {
    ReadRecording(root_.string());
    ADD_FAILURE() << "a corrupt segment was accepted";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "segment_000002/imu.csv") << e.what();
  }
  // Never written over, never read as a dataset.
  EXPECT_THROW(RecordingWriter(root_.string(), d, 0.5), DatasetError);
  EXPECT_FALSE(IsRecording((root_ / "segment_000000").string()));
}

}  // namespace
}  // namespace freedog
