#include "datasets/sim/camera_frame_schedule.h"

#include <algorithm>
#include <cmath>

#include "datasets/random_stream.h"

namespace freedog {

std::vector<CameraFrameTiming> ScheduleCameraFrames(const SimCameraOptions& options, double duration_s,
                                                    uint64_t seed) {
  RandomStream jitter(seed, "camera_jitter");
  RandomStream fault(seed, "camera_stale");
  std::vector<CameraFrameTiming> frames;
  std::vector<CameraFrameTiming> fresh;
  const double period_s = 1.0 / options.rate_hz;
  // The first exposure is the first one whose stamp cannot be negative (a camera running
  // ahead of the state stream, td > 0, stamps its frames before their exposure).
  const int first = std::max(
      0, static_cast<int>(
             std::ceil((options.td_s + 5.0 * options.stamp_jitter_sigma_s) * options.rate_hz - 1e-9)));
  const int count =
      std::max(0, static_cast<int>(std::floor(duration_s * options.rate_hz + 1e-9)) + 1 - first);
  const double stale_probability = options.stale_rate_hz / options.rate_hz;
  int64_t last_arrival = 0;
  bool has_arrival = false;
  // Keeps arrival times strictly increasing whatever the jitter draws.
  auto arrive = [&](int64_t t) {
    if (has_arrival && t <= last_arrival) t = last_arrival + 1;
    last_arrival = t;
    has_arrival = true;
    return t;
  };
  for (int k = 0; k < count; ++k) {
    CameraFrameTiming f;
    f.source = k;
    f.t_exposure_ns = std::llround((k + first) * 1e9 / options.rate_hz);
    // t_true = t_stamp + td  =>  t_stamp = t_exposure - td.
    f.t_stamp_ns =
        std::max<int64_t>(0, f.t_exposure_ns - std::llround(options.td_s * 1e9) +
                                 std::llround(jitter.Gaussian(options.stamp_jitter_sigma_s) * 1e9));
    f.t_arrival_ns =
        arrive(std::max(f.t_stamp_ns, f.t_exposure_ns) + std::llround(options.delivery_delay_s * 1e9));
    frames.push_back(f);
    fresh.push_back(f);
    if (stale_probability <= 0.0 || !fault.Bernoulli(stale_probability)) continue;
    // The fault: half a period later the driver hands over an old frame again, old stamp
    // and all. Candidates are the fresh frames exposed within the age window.
    std::vector<int> candidates;
    for (const CameraFrameTiming& old : fresh) {
      const double age_s = (f.t_exposure_ns - old.t_exposure_ns) * 1e-9;
      if (age_s >= options.stale_min_age_s && age_s <= options.stale_max_age_s)
        candidates.push_back(old.source);
    }
    if (candidates.empty()) continue;
    const int pick = candidates[std::min<size_t>(
        candidates.size() - 1, static_cast<size_t>(fault.Uniform(0.0, 1.0) * candidates.size()))];
    CameraFrameTiming stale = fresh[pick];
    stale.redelivered = true;
    stale.t_arrival_ns = arrive(f.t_arrival_ns + std::llround(0.5 * period_s * 1e9));
    frames.push_back(stale);
  }
  // Late deliveries: a fresh frame arrives late_delay_s after it was due, behind the frames
  // after it (its own stream, so turning it on leaves every other draw as it was).
  const double late_probability = options.late_rate_hz / options.rate_hz;
  if (late_probability > 0.0) {
    RandomStream late(seed, "camera_late");
    for (CameraFrameTiming& f : frames) {
      if (!f.redelivered && late.Bernoulli(late_probability))
        f.t_arrival_ns += std::llround(options.late_delay_s * 1e9);
    }
    std::stable_sort(frames.begin(), frames.end(),
                     [](const CameraFrameTiming& a, const CameraFrameTiming& b) {
                       return a.t_arrival_ns < b.t_arrival_ns;
                     });
    has_arrival = false;
    for (CameraFrameTiming& f : frames) f.t_arrival_ns = arrive(f.t_arrival_ns);
  }
  return frames;
}

}  // namespace freedog
