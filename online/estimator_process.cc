#include "online/estimator_process.h"

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include <opencv2/imgcodecs.hpp>

#include "datasets/calibration.h"
#include "estimation/fused_leg_imu_estimator.h"
#include "freedog.pb.h"
#include "online/wire_eigen.h"

namespace freedog {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace

EstimatorProcess::EstimatorProcess(EstimatorFactory make_estimator, const EstimatorSetup& setup)
    : make_estimator_(std::move(make_estimator)),
      setup_(setup),
      num_joints_(setup.joint_names.size()),
      num_feet_(setup.foot_names.size()) {
  if (!make_estimator_) throw std::invalid_argument("EstimatorProcess: no estimator factory");
  // Images come over the wire: a frame's pixels are the PNG of the message being handled.
  setup_.load_image = [this](const CameraFrame&) -> cv::Mat {
    if (!current_png_ || current_png_->empty()) return cv::Mat();
    const cv::Mat bytes(1, static_cast<int>(current_png_->size()), CV_8UC1,
                        const_cast<char*>(current_png_->data()));
    return cv::imdecode(bytes, cv::IMREAD_COLOR);  // empty when not a decodable image: counted
  };
  setup_.frame_detections = nullptr;
  estimator_ = make_estimator_();
  if (!estimator_) throw std::invalid_argument("EstimatorProcess: the factory made no estimator");
  estimator_->Initialize(setup_);
}

void EstimatorProcess::LoadCalibration(const std::string& path) {
  setup_.calibration = ReadCalibrationYaml(path, path);  // throws DatasetError, loses nothing
  ++calibrations_loaded_;
}

void EstimatorProcess::Reset(int64_t t_ns, const Rigid3d& T_w_b) {
  EstimatorSetup setup = setup_;
  setup.initial_pose = {t_ns, T_w_b.t, T_w_b.q.normalized()};
  std::unique_ptr<Estimator> fresh = make_estimator_();
  fresh->Initialize(setup);  // throws before anything changes
  estimator_ = std::move(fresh);
  setup_ = setup;
  last_stamp_.clear();
  latest_joints_.reset();
  reset_ns_ = t_ns;
  poses_published_ = 0;
  solves_reported_ = 0;
  finished_ = false;
  ++resets_;
}

std::vector<std::string> EstimatorProcess::Handle(const void* data, size_t size, int64_t t_received_ns) {
  std::vector<std::string> out;
  const DecodedSensor d = DecodeSensorMessage(data, size, num_joints_, num_feet_);
  if (d.reject != WireReject::kMalformed) {
    // Sequence numbers of what parsed: a jump past the highest seen is what the transport
    // lost; a number at or below it is a re-delivery or a restarted sender, not a loss.
    if (have_sequence_ && d.sequence > max_sequence_ + 1) lost_ += d.sequence - max_sequence_ - 1;
    if (!have_sequence_ || d.sequence > max_sequence_) max_sequence_ = d.sequence;
    have_sequence_ = true;
  }
  if (d.reject != WireReject::kNone) {
    Count(&rejected_, WireRejectName(d.reject));
    return out;
  }
  if (d.end_of_stream) {
    if (!finished_) estimator_->Finish();
    if (recorder_) recorder_->Finish();
    finished_ = true;
    return out;
  }
  if (finished_) {
    Count(&rejected_, "after_end");
    return out;
  }
  const OwnedMeasurement& sample = *d.sample;
  std::string stream = StreamName(sample);
  if (const MocapSample* m = std::get_if<MocapSample>(&sample)) stream += "/" + m->object;
  const int64_t t_ns = MeasurementTime(AsMeasurement(sample));
  if (reset_ns_ && t_ns < *reset_ns_) {
    Count(&rejected_, "before_reset");
    return out;
  }
  const CameraImageSample* image = std::get_if<CameraImageSample>(&sample);
  // Camera frames come late and out of order by nature, and a re-delivered one repeats its
  // stamp: the camera front end sorts that out (and counts it), not the stream check.
  if (!image) {
    const auto last = last_stamp_.find(stream);
    if (last != last_stamp_.end() && t_ns <= last->second) {
      Count(&rejected_, t_ns == last->second ? "duplicate" : "out_of_order");
      return out;
    }
    last_stamp_[stream] = t_ns;
  }
  Count(&received_, StreamName(sample));
  if (recorder_) {
    std::visit(
        [&](const auto& s) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(s)>, CameraImageSample>) recorder_->Add(s);
        },
        sample);
  }
  current_png_ = image ? &image->png : nullptr;
  estimator_->Add(AsMeasurement(sample));
  current_png_ = nullptr;
  if (const JointSample* j = std::get_if<JointSample>(&sample); j && observer_) latest_joints_ = *j;
  const std::vector<StampedPose>& trajectory = estimator_->trajectory();
  for (; poses_published_ < trajectory.size(); ++poses_published_)
    out.push_back(StateMessage(trajectory[poses_published_], d.t_sent_ns, t_received_ns));
  if (!out.empty()) latencies_ms_.push_back(1e-6 * static_cast<double>(MonotonicNowNs() - t_received_ns));
  return out;
}

std::string EstimatorProcess::StateMessage(const StampedPose& pose, int64_t input_sent_ns,
                                           int64_t input_received_ns) {
  wire::OutputMessage message;
  message.mutable_header()->set_schema_version(kWireSchemaVersion);
  message.mutable_header()->set_sequence(output_sequence_++);
  wire::State* s = message.mutable_state();
  s->set_t_ns(pose.t_ns);
  FromEigen(pose.p, s->mutable_p_w_b());
  FromEigen(pose.q, s->mutable_q_w_b());
  if (const auto* fused = dynamic_cast<const FusedLegImuEstimator*>(estimator_.get());
      fused && fused->initialized()) {
    const NodeState node = fused->latest_node();
    FromEigen(node.v_w_b, s->mutable_v_w_b());
    FromEigen(node.gyro_bias, s->mutable_gyro_bias());
    FromEigen(node.accel_bias, s->mutable_accel_bias());
    for (size_t k = 0; k < num_feet_ && k < fused->contact_estimate().contact.size(); ++k)
      s->add_contact(fused->contact_estimate().contact[k]);
  }
  // The pose covariance where the estimator computed one for this very pose (the newest
  // node's, every covariance_every_nodes nodes: 1 Hz by default).
  if (const std::vector<StampedPoseCovariance>* covariances = estimator_->pose_covariances();
      covariances && !covariances->empty() && covariances->back().t_ns == pose.t_ns) {
    const Eigen::Matrix<double, 6, 6>& C = covariances->back().covariance;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) s->add_covariance(C(r, c));
    }
  }
  s->set_input_sent_ns(input_sent_ns);
  s->set_input_received_ns(input_received_ns);
  ++states_;
  message.mutable_header()->set_t_sent_ns(MonotonicNowNs());
  std::string bytes = message.SerializeAsString();
  // The observer (the live view) after the state is encoded: it never delays it by more than
  // its own queueing.
  if (observer_) observer_(*s, latest_joints_ ? &*latest_joints_ : nullptr, estimator_.get());
  return bytes;
}

std::string EstimatorProcess::HealthMessage(int64_t t_sent_ns, bool end_period) {
  wire::OutputMessage message;
  message.mutable_header()->set_schema_version(kWireSchemaVersion);
  message.mutable_header()->set_sequence(output_sequence_++);
  message.mutable_header()->set_t_sent_ns(t_sent_ns);
  wire::Health* h = message.mutable_health();
  if (!estimator_->trajectory().empty()) h->set_t_ns(estimator_->trajectory().back().t_ns);
  for (const auto& [k, v] : received_) (*h->mutable_received())[k] = v;
  // Input rates since the last health message, on the host's clock.
  if (last_health_ns_ > 0 && t_sent_ns > last_health_ns_) {
    const double seconds = 1e-9 * static_cast<double>(t_sent_ns - last_health_ns_);
    for (const auto& [k, v] : received_)
      (*h->mutable_rates_hz())[k] = static_cast<double>(v - received_at_last_health_[k]) / seconds;
  }
  if (end_period) {
    last_health_ns_ = t_sent_ns;
    received_at_last_health_ = received_;
  }
  for (const auto& [k, v] : rejected_) (*h->mutable_rejected())[k] = v;
  // What the estimator itself rejected (its own checks behind these).
  if (estimator_->health().rejected > 0)
    (*h->mutable_rejected())["estimator"] = estimator_->health().rejected;
  h->set_lost(lost_);
  h->set_states(states_);
  h->set_latency_p50_ms(Median(latencies_ms_));
  h->set_latency_max_ms(
      latencies_ms_.empty() ? 0.0 : *std::max_element(latencies_ms_.begin(), latencies_ms_.end()));
  if (end_period) latencies_ms_.clear();
  if (const auto* fused = dynamic_cast<const FusedLegImuEstimator*>(estimator_.get())) {
    const std::vector<double>& solves = fused->solve_times_s();
    std::vector<double> recent_ms;
    for (size_t i = solves_reported_; i < solves.size(); ++i) recent_ms.push_back(1e3 * solves[i]);
    if (end_period) solves_reported_ = solves.size();
    h->set_solve_p50_ms(Median(recent_ms));
    const FusedLegImuHealth& f = fused->fused_health();
    h->set_solver_budget_hits(f.solver_time_limit_hits);
    (*h->mutable_estimator_events())["imu_gaps"] = f.imu_gaps;
    (*h->mutable_estimator_events())["encoder_jumps"] = f.encoder_jumps;
    (*h->mutable_estimator_events())["slips_released"] = f.slips_released;
    (*h->mutable_estimator_events())["unusable_solves"] = f.unusable_solves;
  }
  if (recorder_) {
    h->set_segments_recorded(recorder_->segments_written());
    h->set_segments_failed(recorder_->segments_failed());
  }
  h->set_resets(resets_);
  h->set_calibrations_loaded(calibrations_loaded_);
  h->set_finished(finished_);
  return message.SerializeAsString();
}

}  // namespace freedog
