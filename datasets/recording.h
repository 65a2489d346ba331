// A recording: what an online process received, written as it goes into a folder of
// segments, each a complete dataset of the project's format (segment_000000/, ...), written
// atomically when it closes (WriteDataset: a temporary sibling renamed into place). A process
// killed with kill -9 loses only the segment it had open; everything closed before reads
// back and validates (ReadRecording), and freedog-replay plays a recording like a dataset.
#ifndef FREEDOG_DATASETS_RECORDING_H_
#define FREEDOG_DATASETS_RECORDING_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "datasets/dataset.h"

namespace freedog {

class RecordingWriter {
 public:
  // `dir` must not exist or be empty (throws DatasetError otherwise). `header` gives the
  // segments' info, calibration, markers, joint and foot names (its samples are ignored). A
  // segment closes once it spans segment_s of robot time (and holds a joint sample, which
  // every dataset needs).
  RecordingWriter(const std::string& dir, const Dataset& header, double segment_s);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void Add(const ImuSample& s);
  void Add(const JointSample& s);
  void Add(const FootForceSample& s);
  void Add(const MocapSample& s);
  // Closes the open segment (also done by the destructor, errors then swallowed).
  void Finish();

  size_t segments_written() const { return segments_; }
  // Segments that could not be written (I/O error, a dataset the format refuses): counted,
  // the recording goes on; the first error's text.
  size_t segments_failed() const { return failed_; }
  const std::string& first_error() const { return first_error_; }

 private:
  void MaybeClose(int64_t t_ns);
  void Close();

  std::string dir_;
  Dataset segment_;
  double segment_s_;
  bool have_start_ = false;
  int64_t start_ns_ = 0;
  size_t segments_ = 0;
  size_t failed_ = 0;
  std::string first_error_;
};

// The segment folders of a recording, in order (segment_NNNNNN; anything else, such as a
// writer's temporary folder left by a kill, is ignored).
std::vector<std::string> RecordingSegments(const std::string& dir);
bool IsRecording(const std::string& dir);

// Every segment read (validated, ReadDataset) and joined into one dataset: the first
// segment's header, every stream concatenated. Throws DatasetError naming the segment when
// one is invalid, or when a stream goes back in time across segments.
Dataset ReadRecording(const std::string& dir);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_RECORDING_H_
