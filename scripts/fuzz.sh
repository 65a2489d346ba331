#!/usr/bin/env bash
# libFuzzer harnesses (fuzz/*_fuzzer.cc), built with clang's -fsanitize=fuzzer,address,undefined
# into ${FUZZ_BUILD_DIR:-build-fuzz}/, each run for SECONDS (default 60) on its corpus in
# fuzz/corpus/<name>/, which grows with what it finds (commit it). A crash stops the run
# and leaves its input in build-fuzz/artifacts/ (turn it into a regression test, fix it).
#   scripts/fuzz.sh [SECONDS] [NAME ...]      SECONDS 0: only re-run the corpus (regression)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
names=("$@")
[ ${#names[@]} -eq 0 ] && names=(sensor_message csv_reader calibration_yaml)

if ! command -v clang++ > /dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "ok installed"; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
bash "$root/scripts/install-deps.sh"
out="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
mkdir -p "$out/artifacts"
protoc -I "$root/online/proto" --cpp_out="$out" "$root/online/proto/freedog.proto"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$root" -I"$out" -I/usr/include/eigen3 -I/usr/include/opencv4)
build() {  # name sources... -- libraries...
  local name="$1"; shift
  local sources=() libs=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do sources+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  libs=("$@")
  if [ ! -x "$out/$name" ] || [ -n "$(find "${sources[@]}" -newer "$out/$name" 2>/dev/null)" ]; then
    echo "fuzz: building $name"
    clang++ "${flags[@]}" "${sources[@]}" -o "$out/$name" "${libs[@]}"
  fi
}
for name in "${names[@]}"; do
  case "$name" in
    sensor_message)
      build sensor_message_fuzzer "$root/fuzz/sensor_message_fuzzer.cc" "$root/online/sensor_codec.cc" \
        "$out/freedog.pb.cc" "$root/datasets/measurements.cc" -- -lprotobuf ;;
    csv_reader)
      build csv_reader_fuzzer "$root/fuzz/csv_reader_fuzzer.cc" "$root/datasets/csv_reader.cc" \
        "$root/datasets/dataset_error.cc" "$root/datasets/number_format.cc" -- ;;
    calibration_yaml)
      build calibration_yaml_fuzzer "$root/fuzz/calibration_yaml_fuzzer.cc" "$root/datasets/calibration.cc" \
        "$root/datasets/yaml_fields.cc" "$root/datasets/dataset_error.cc" "$root/datasets/number_format.cc" \
        -- -lyaml-cpp ;;
    *) echo "fuzz: unknown harness '$name' (sensor_message, csv_reader, calibration_yaml)"; exit 2 ;;
  esac
  corpus="$root/fuzz/corpus/$name"
  mkdir -p "$corpus"
  if [ "$seconds" = 0 ]; then
    echo "fuzz: $name over its corpus ($(ls "$corpus" | wc -l) inputs)"
    "$out/${name}_fuzzer" -runs=0 -artifact_prefix="$out/artifacts/${name}-" "$corpus"
  else
    echo "fuzz: $name for $seconds s"
    "$out/${name}_fuzzer" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$out/artifacts/${name}-" \
      "$corpus" 2>&1 | grep -E "^#[0-9]+ +(INITED|DONE)|stat::number_of_executed_units|stat::peak_rss|ERROR|SUMMARY|cov:" | tail -n 6
  fi
done
