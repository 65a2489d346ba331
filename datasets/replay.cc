#include "datasets/replay.h"

namespace freedog {

DatasetReplay::DatasetReplay(const Dataset& dataset) : dataset_(dataset) {}

void DatasetReplay::Reset() {
  next_.fill(0);
  position_ = 0;
}

size_t DatasetReplay::StreamSize(size_t stream) const {
  switch (stream) {
    case 0:
      return dataset_.imu.size();
    case 1:
      return dataset_.joints.size();
    case 2:
      return dataset_.feet.size();
    case 3:
      return dataset_.mocap.size();
    default:
      return dataset_.frames.size();
  }
}

int64_t DatasetReplay::StreamTime(size_t stream) const {
  const size_t i = next_[stream];
  switch (stream) {
    case 0:
      return dataset_.imu[i].t_ns;
    case 1:
      return dataset_.joints[i].t_ns;
    case 2:
      return dataset_.feet[i].t_ns;
    case 3:
      return dataset_.mocap[i].t_ns;
    default:
      return dataset_.frames[i].t_arrival_ns.value_or(dataset_.frames[i].t_ns);
  }
}

size_t DatasetReplay::size() const {
  size_t total = 0;
  for (size_t s = 0; s < kStreams; ++s) total += StreamSize(s);
  return total;
}

bool DatasetReplay::Next(Measurement* out) {
  // Five streams: a linear scan beats a heap. The strict '<' keeps the lower stream index
  // on ties, which is the documented tie order.
  size_t best = kStreams;
  int64_t best_t = 0;
  for (size_t s = 0; s < kStreams; ++s) {
    if (next_[s] >= StreamSize(s)) continue;
    const int64_t t = StreamTime(s);
    if (best == kStreams || t < best_t) {
      best = s;
      best_t = t;
    }
  }
  if (best == kStreams) return false;
  const size_t i = next_[best]++;
  ++position_;
  switch (best) {
    case 0:
      *out = &dataset_.imu[i];
      break;
    case 1:
      *out = &dataset_.joints[i];
      break;
    case 2:
      *out = &dataset_.feet[i];
      break;
    case 3:
      *out = &dataset_.mocap[i];
      break;
    default:
      *out = &dataset_.frames[i];
      break;
  }
  return true;
}

}  // namespace freedog
