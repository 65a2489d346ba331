#ifndef FREEDOG_DATASETS_DATASET_H_
#define FREEDOG_DATASETS_DATASET_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/calibration.h"
#include "datasets/dataset_error.h"
#include "datasets/marker_map.h"
#include "datasets/measurements.h"

namespace freedog {

// The on-disk dataset format `freedog-dataset`, version 1 (docs/architecture.md, "Dataset
// format"). A dataset is a folder:
//
//   dataset.yaml          REQUIRED  format, version, robot [, scenario, seed, rates, notes]
//   joints.csv            REQUIRED  t_ns, q_<joint>... [, dq_<joint>...] [, tau_<joint>...]
//   calibration.yaml      optional  see calibration.h
//   markers.yaml          optional  the markers to detect and their surveyed poses (marker_map.h)
//   imu.csv               optional  t_ns, wx, wy, wz, ax, ay, az [, qw, qx, qy, qz]
//   feet.csv              optional  t_ns, f_<foot>...
//   mocap.csv             optional  t_ns, object, px, py, pz, qw, qx, qy, qz
//   cam0/frames.csv       optional  t_ns, file [, t_arrival_ns]  (+ the PNG files, in cam0/)
//   truth/body.csv        optional  t_ns, px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz
//   truth/contacts.csv    optional  t_ns, c_<foot>..., slip_<foot>..., [roll_<foot>...]
//   truth/stances.csv     optional  foot, t_start_ns, t_end_ns, slide_m, roll_m, centre_motion_m, slip
//   truth/calibration.yaml optional same schema as calibration.yaml
//   truth/markers.yaml    optional  same schema as markers.yaml: every marker's true pose
//   truth/robot.urdf      optional  the robot as simulated (URDF text, kept byte for byte)
//
// Rules the reader enforces:
// - Joint and foot names come from the CSV headers, in column order, so any robot works.
//   If dq_ or tau_ columns are present, there is one per joint, in the q_ order.
//   Foot names in feet.csv and truth/contacts.csv must agree when both exist.
// - Timestamps strictly increase in every file, except mocap.csv: there rows of different
//   objects may share a time stamp (one mocap frame tracks several objects), so t_ns is
//   non-decreasing overall and strictly increasing per object; and cam0/frames.csv with
//   its optional t_arrival_ns column: rows in arrival order, t_arrival_ns strictly
//   increasing, t_ns free to repeat or go backwards (a driver re-delivering an old frame
//   with its old stamp, §5.2.3). A file may then be listed again, with the same t_ns.
// - Every number is finite; quaternions are unit within ReadOptions tolerance.
// - Every image named in cam0/frames.csv exists; file names are plain relative names
//   ending in ".png" (no directories).
// - Unknown columns and unknown YAML keys are errors (a typo must not go unnoticed).
// Optional files that are absent leave their vectors empty. The files are written
// with a "t_ns,..." header without spaces; the reader accepts spaces around fields.

inline constexpr const char* kDatasetFormatName = "freedog-dataset";
inline constexpr int kDatasetFormatVersion = 1;

// dataset.yaml.
struct DatasetInfo {
  std::string format = kDatasetFormatName;
  int version = kDatasetFormatVersion;
  std::string robot;                       // required, e.g. "littledog"
  std::string scenario;                    // e.g. "flat_trot"; empty when not given
  uint64_t seed = 0;                       // random seed the data was generated with (0 when not given)
  std::map<std::string, double> rates_hz;  // nominal sensor rates, e.g. imu -> 100
  std::string notes;
};

// Pixels of one camera frame, for the writer. Exactly one of the two must be set:
// `source_png` (an existing PNG file, copied byte for byte) or `pixels` (encoded to PNG).
struct FrameImage {
  std::string source_png;
  cv::Mat pixels;
};

// Simulator ground truth (truth/); everything optional.
struct DatasetTruth {
  std::vector<BodyStateSample> body;
  std::vector<ContactSample> contacts;
  std::vector<StanceSample> stances;
  std::optional<Calibration> calibration;
  // The markers' true poses (sigmas 0), for scoring a marker map or the estimator's landmarks.
  std::optional<MarkerMap> markers;
  // The simulated robot as URDF text (RobotModel::FromUrdfFile loads truth/robot.urdf): a
  // physically different one from the nominal description the estimators use
  // (datasets/sim/robot_variation.h). Empty: no file. Not parsed here (the dataset layer
  // knows no robot model); read and written byte for byte.
  std::string robot_urdf;

  bool empty() const {
    return body.empty() && contacts.empty() && stances.empty() && !calibration && !markers &&
           robot_urdf.empty();
  }
};

struct Dataset {
  DatasetInfo info;
  Calibration calibration;
  // markers.yaml: what a camera front end looks for and, if surveyed, where (absent: no file).
  std::optional<MarkerMap> markers;
  std::vector<std::string> joint_names;  // from joints.csv q_ columns, without "q_"
  std::vector<std::string> foot_names;   // from feet.csv f_ / truth contacts c_ columns
  std::vector<JointSample> joints;
  std::vector<ImuSample> imu;
  std::vector<FootForceSample> feet;
  std::vector<MocapSample> mocap;
  std::vector<CameraFrame> frames;
  // Parallel to `frames` (or empty when there are no frames). ReadDataset fills
  // source_png with the absolute path of each image (and pixels if
  // ReadOptions::load_images), so writing a read dataset copies the PNGs unchanged.
  std::vector<FrameImage> frame_images;
  DatasetTruth truth;
};

struct ReadOptions {
  // Decode every PNG into FrameImage::pixels. Off by default: estimators load images
  // lazily and a long dataset does not fit in memory decoded.
  bool load_images = false;
  // Read truth/ if present. Turn off to make sure an estimator cannot see it.
  bool read_truth = true;
  // How far |q| of a stored quaternion may be from 1. Loose enough for quaternions
  // printed by other tools with 6 decimals, tight enough to catch a swapped column.
  double quaternion_norm_tolerance = 1e-3;

  bool IsValid(std::string* error) const;
};

struct WriteOptions {
  // Replace an existing non-empty folder. Off by default so a dataset is never lost by
  // accident. An empty existing folder is always replaced.
  bool overwrite = false;
  // Write truth/ (when the dataset has any). Turn off to produce what a real robot
  // would record.
  bool write_truth = true;

  bool IsValid(std::string* error) const;
};

// Reads and validates the dataset in folder `dir`. All or nothing: any problem throws
// DatasetError (file relative to `dir`, line, field) and returns nothing.
Dataset ReadDataset(const std::string& dir, const ReadOptions& options = {});

// Writes `dataset` to folder `dir` atomically: everything goes into a temporary sibling
// folder first, which is renamed onto `dir` only when complete; on any error nothing is
// left behind and an existing `dir` is untouched. Throws DatasetError if `dir` exists and
// is not empty (unless options.overwrite), if the dataset is inconsistent (vector sizes
// versus names, timestamp order, frame images missing) or on I/O failure.
void WriteDataset(const Dataset& dataset, const std::string& dir, const WriteOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_DATASETS_DATASET_H_
