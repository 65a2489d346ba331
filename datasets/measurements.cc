#include "datasets/measurements.h"

namespace freedog {

int64_t MeasurementTime(const Measurement& measurement) {
  return std::visit([](const auto* sample) { return sample->t_ns; }, measurement);
}

int64_t ReplayTime(const Measurement& measurement) {
  if (const auto* frame = std::get_if<const CameraFrame*>(&measurement)) {
    return (*frame)->t_arrival_ns.value_or((*frame)->t_ns);
  }
  return MeasurementTime(measurement);
}

}  // namespace freedog
