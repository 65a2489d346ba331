// The core of freedog-estimator, apart from its sockets: sensor messages in (as received,
// with their receive time), the fused state and health out (encoded OutputMessages, ready
// to publish). Everything a message can get wrong is checked here and counted by reason in
// the health message: what the codec rejects (sensor_codec.h), and per stream a stamp equal
// to the last one (duplicate) or older (out of order); a jump in the sender's sequence
// numbers is counted as lost. What passes goes to the estimator in arrival order, so a replay of a
// dataset gives the estimator exactly what freedog-bench gives it.
//
// Camera images (CameraImage) go to the estimator as frames whose pixels are the message's
// PNG, decoded when the estimator asks (its camera front end, for the marker estimators; the
// others ignore frames). They are not recorded yet (a recording holds the other streams).
//
// Output: one State per pose the estimator outputs (the fused estimator's joint tick, which
// on LittleDog is also the IMU's 100 Hz), with the newest window node's velocity and biases
// and the contact detector's feet.
#ifndef FREEDOG_ONLINE_ESTIMATOR_PROCESS_H_
#define FREEDOG_ONLINE_ESTIMATOR_PROCESS_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "datasets/recording.h"
#include "estimation/estimator.h"
#include "freedog.pb.h"
#include "kinematics/rigid_transform.h"
#include "online/sensor_codec.h"

namespace freedog {

class EstimatorProcess {
 public:
  using EstimatorFactory = std::function<std::unique_ptr<Estimator>()>;
  // Makes the estimator and initializes it with `setup` (throws what Initialize throws); a
  // reset makes another.
  EstimatorProcess(EstimatorFactory make_estimator, const EstimatorSetup& setup);

  // Starts again from T_w_b at t_ns (Command.Reset): a new estimator with that start; the
  // stamp checks start afresh, samples stamped before t_ns are refused (before_reset), the
  // counts go on. Throws what Initialize throws (the process
  // keeps its previous estimator then).
  void Reset(int64_t t_ns, const Rigid3d& T_w_b);

  // One message from the sensor socket, received at t_received_ns (MonotonicNowNs). Returns
  // the OutputMessages it produced (states; none for a rejected message).
  std::vector<std::string> Handle(const void* data, size_t size, int64_t t_received_ns);
  // The health message now (counts since the start; rates, latency and solve time since the
  // last period's end), stamped t_sent_ns. end_period: the 1-Hz message, which starts the
  // next period; false for a status reply, which only looks.
  std::string HealthMessage(int64_t t_sent_ns, bool end_period = true);

  // Called with every state published, the newest joint sample (nullptr before the first) and
  // the estimator (for what the observer computes itself, such as a covariance).
  using StateObserver = std::function<void(const wire::State&, const JointSample*, Estimator*)>;
  void SetStateObserver(StateObserver observer) { observer_ = std::move(observer); }

  // Records every sample that passes the checks (datasets/recording.h), from now on.
  void SetRecorder(std::unique_ptr<RecordingWriter> recorder) { recorder_ = std::move(recorder); }
  RecordingWriter* recorder() { return recorder_.get(); }

  // Reads calibration.yaml at `path` for the next reset (Command.LoadCalibration): the running
  // estimate goes on with the calibration it started with. Throws DatasetError naming the
  // file, line and field of a bad file; nothing changes then.
  void LoadCalibration(const std::string& path);
  const EstimatorSetup& setup() const { return setup_; }

  bool finished() const { return finished_; }
  uint64_t states_published() const { return states_; }
  uint64_t resets() const { return resets_; }
  const std::map<std::string, uint64_t>& rejected() const { return rejected_; }
  const std::map<std::string, uint64_t>& received() const { return received_; }
  uint64_t lost() const { return lost_; }
  const Estimator& estimator() const { return *estimator_; }

 private:
  std::string StateMessage(const StampedPose& pose, int64_t input_sent_ns, int64_t input_received_ns);
  void Count(std::map<std::string, uint64_t>* counts, const std::string& key) { ++(*counts)[key]; }

  EstimatorFactory make_estimator_;
  EstimatorSetup setup_;
  std::unique_ptr<Estimator> estimator_;
  std::unique_ptr<RecordingWriter> recorder_;
  StateObserver observer_;
  std::optional<JointSample> latest_joints_;
  const std::string* current_png_ = nullptr;  // the image of the frame being handled
  uint64_t resets_ = 0;
  uint64_t calibrations_loaded_ = 0;
  int64_t last_health_ns_ = 0;
  std::map<std::string, uint64_t> received_at_last_health_;
  std::optional<int64_t> reset_ns_;  // samples before the last reset's time are refused
  size_t num_joints_ = 0;
  size_t num_feet_ = 0;
  std::map<std::string, int64_t> last_stamp_;  // per stream (mocap per object)
  std::map<std::string, uint64_t> received_;
  std::map<std::string, uint64_t> rejected_;
  bool have_sequence_ = false;
  uint64_t max_sequence_ = 0;
  uint64_t lost_ = 0;
  uint64_t output_sequence_ = 0;
  uint64_t states_ = 0;
  size_t poses_published_ = 0;
  size_t solves_reported_ = 0;
  std::vector<double> latencies_ms_;  // since the last health message
  bool finished_ = false;
};

}  // namespace freedog

#endif  // FREEDOG_ONLINE_ESTIMATOR_PROCESS_H_
