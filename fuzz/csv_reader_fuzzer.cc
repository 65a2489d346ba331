// libFuzzer harness: the dataset's CSV reader (datasets/csv_reader.h) on arbitrary file
// contents. Every problem must be a DatasetError naming the file; nothing else may escape.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "datasets/csv_reader.h"
#include "datasets/dataset_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/freedog_csv_fuzz_" + std::to_string(::getpid()) + ".csv";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    freedog::CsvReader csv(path, "fuzz.csv");
    while (csv.NextRow()) {
      for (size_t c = 0; c < csv.header().size(); ++c) {
        (void)csv.Field(c);
        try {
          (void)csv.Double(c);
        } catch (const freedog::DatasetError& e) {
          if (e.file() != "fuzz.csv") std::abort();
        }
        try {
          (void)csv.Int64(c);
        } catch (const freedog::DatasetError& e) {
          if (e.file() != "fuzz.csv") std::abort();
        }
      }
    }
  } catch (const freedog::DatasetError& e) {
    if (e.file() != "fuzz.csv") std::abort();
  }
  return 0;
}
