// libFuzzer harness: calibration.yaml's reader (datasets/calibration.h) on arbitrary file
// contents. Every problem must be a DatasetError naming the file; nothing else may escape
// (a yaml-cpp exception, a NaN accepted).
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "datasets/calibration.h"
#include "datasets/dataset_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/freedog_calibration_fuzz_" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const freedog::Calibration c = freedog::ReadCalibrationYaml(path, "calibration.yaml");
    if (c.td_s && !std::isfinite(*c.td_s)) std::abort();
    if (c.T_b_c && (!c.T_b_c->translation.allFinite() || !c.T_b_c->rotation.coeffs().allFinite()))
      std::abort();
    for (const auto& [key, value] : c.noise) {
      if (!std::isfinite(value)) std::abort();
    }
  } catch (const freedog::DatasetError& e) {
    if (e.file() != "calibration.yaml") std::abort();
  }
  return 0;
}
