// PNG encoding of the simulator's camera frames: the dataset writer's own encoder
// (datasets/png_file.h: Paeth rows, Huffman-only deflate) against libspng and against
// libdeflate behind the same Paeth filter, on 640x480 frames rendered as freedog-sim renders
// them (SimCamera: supersampling 1, noise sigma 1.5) of the ground and obstacles scenes, in
// colour (CV_8UC3, what the simulator writes) and grey (CV_8UC1). Every encoded file is
// decoded again and must give the exact pixels; the counter `bytes` is the file size.
// libspng and libdeflate come from libspng-dev and libdeflate-dev (scripts/install-deps.sh);
// run with --benchmark_format=json for the medians of 5 repetitions.
//
// Measured on the shared 2-core machine (load average ~4: other builds running), median of 5
// repetitions in ms per frame, and file size, ground / obstacles scene; every file decoded
// to the exact pixels:
//   colour  ours (Paeth, Huffman only)     4.0 / 4.1 ms    406 / 408 KB
//           libspng, its defaults         183 / 248 ms     394 / 398 KB  (zlib default level, adaptive
//           filters) libspng, level 1, Huffman      18.5 / 18.7 ms  404 / 407 KB  (Paeth filter) libdeflate
//           level 1              9.4 / 9.4 ms   454 / 457 KB  (our Paeth rows) libdeflate level
//           6             35.7 / 36.0 ms  429 / 432 KB
//   grey    ours                            1.2 / 1.2 ms   120 / 121 KB
//           libspng, its defaults          73.8 / 75.3 ms  121 / 122 KB
//           libspng, level 1, Huffman       5.8 / 5.9 ms   119 / 120 KB
//           libdeflate level 1              2.7 / 2.8 ms   137 / 138 KB
//           libdeflate level 6             15.5 / 14.7 ms  128 / 130 KB
// Ours is the fastest (2.3x libdeflate level 1, whose files are 12 % larger; 4.6x libspng at
// the same size) and within 3 % of the smallest file, so the dataset writer keeps it.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#if defined(FREEDOG_BENCH_SPNG)
#include <spng.h>
#endif
#if defined(FREEDOG_BENCH_LIBDEFLATE)
#include <libdeflate.h>
#endif

#include "datasets/png_file.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/sim_camera.h"
#include "datasets/sim/sim_scene.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// Frame `scene` (0 ground, 1 obstacles), colour or grey, from the robot's starting pose.
const cv::Mat& Frame(int scene, bool grey) {
  static const std::vector<cv::Mat> frames = [] {
    cv::setNumThreads(1);
    const RobotModel robot = RobotModel::LittleDog();
    const Rigid3d T_w_c = Rigid3d::FromTranslation(Eigen::Vector3d(0, 0, 0.1503)) * robot.T_b_c();
    const SimCameraOptions camera;
    CameraRendererOptions renderer_options;
    renderer_options.supersampling = camera.supersampling;
    const CameraRenderer renderer(SimCamera::IntrinsicsFor(640, 480), renderer_options);
    std::vector<cv::Mat> out;
    for (const char* kind : {"ground", "obstacles"}) {
      SimSceneOptions scene_options;
      scene_options.kind = kind;
      PhotometricOptions photometric;
      photometric.noise_sigma = camera.noise_sigma;
      photometric.noise_seed = 1;
      const cv::Mat colour = renderer.Render(MakeSimScene(scene_options, T_w_c, 0), T_w_c, photometric);
      cv::Mat g;
      cv::cvtColor(colour, g, cv::COLOR_BGR2GRAY);
      out.push_back(colour);
      out.push_back(g);
    }
    return out;
  }();
  return frames[2 * scene + (grey ? 1 : 0)];
}

using Encoder = bool (*)(const cv::Mat& image, std::vector<uint8_t>* png);

#if defined(FREEDOG_BENCH_SPNG)
// libspng with zlib's `level` and `strategy` (-1: libspng's defaults) and its filter choice.
bool EncodeSpng(const cv::Mat& image, std::vector<uint8_t>* png, int level, int strategy, int filters) {
  cv::Mat rgb;
  if (image.channels() == 3) {
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  } else {
    rgb = image;
  }
  spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
  if (!ctx) return false;
  spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1);
  if (level >= 0) spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, level);
  if (strategy >= 0) spng_set_option(ctx, SPNG_IMG_COMPRESSION_STRATEGY, strategy);
  if (filters >= 0) spng_set_option(ctx, SPNG_FILTER_CHOICE, filters);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<uint32_t>(rgb.cols);
  ihdr.height = static_cast<uint32_t>(rgb.rows);
  ihdr.bit_depth = 8;
  ihdr.color_type = rgb.channels() == 3 ? SPNG_COLOR_TYPE_TRUECOLOR : SPNG_COLOR_TYPE_GRAYSCALE;
  spng_set_ihdr(ctx, &ihdr);
  const size_t bytes = rgb.total() * rgb.elemSize();
  int error = spng_encode_image(ctx, rgb.data, bytes, SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
  size_t length = 0;
  void* buffer = error ? nullptr : spng_get_png_buffer(ctx, &length, &error);
  spng_ctx_free(ctx);
  if (!buffer) return false;
  png->assign(static_cast<uint8_t*>(buffer), static_cast<uint8_t*>(buffer) + length);
  std::free(buffer);
  return true;
}
bool SpngDefault(const cv::Mat& image, std::vector<uint8_t>* png) {
  return EncodeSpng(image, png, -1, -1, -1);
}
bool SpngFast(const cv::Mat& image, std::vector<uint8_t>* png) {
  return EncodeSpng(image, png, 1, 2 /* Z_HUFFMAN_ONLY */, SPNG_FILTER_CHOICE_PAETH);
}
#endif

#if defined(FREEDOG_BENCH_LIBDEFLATE)
void PutU32(std::vector<uint8_t>* out, uint32_t v) {
  for (int k = 3; k >= 0; --k) out->push_back(static_cast<uint8_t>(v >> (8 * k)));
}

void PutChunk(std::vector<uint8_t>* out, const char type[4], const uint8_t* data, size_t n) {
  PutU32(out, static_cast<uint32_t>(n));
  const size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  if (n > 0) out->insert(out->end(), data, data + n);
  PutU32(out, libdeflate_crc32(0, out->data() + start, n + 4));
}

// The rows filtered as EncodePngHuffman filters them (Paeth, RGB order), compressed by
// libdeflate's zlib at `level`.
bool EncodeLibdeflate(const cv::Mat& image, std::vector<uint8_t>* png, int level) {
  const int w = image.cols, h = image.rows, c = image.channels();
  const size_t stride = static_cast<size_t>(w) * c;
  std::vector<uint8_t> filtered((stride + 1) * h);
  std::vector<uint8_t> rows(2 * stride, 0);
  uint8_t* prev = rows.data();
  uint8_t* cur = rows.data() + stride;
  for (int v = 0; v < h; ++v) {
    const uint8_t* src = image.ptr<uint8_t>(v);
    if (c == 3) {
      for (int u = 0; u < w; ++u) {
        cur[3 * u] = src[3 * u + 2];
        cur[3 * u + 1] = src[3 * u + 1];
        cur[3 * u + 2] = src[3 * u];
      }
    } else {
      std::memcpy(cur, src, stride);
    }
    uint8_t* d = filtered.data() + (stride + 1) * v;
    *d++ = 4;  // Paeth
    for (int k = 0; k < c; ++k) d[k] = static_cast<uint8_t>(cur[k] - prev[k]);
    for (size_t k = c; k < stride; ++k) {
      const int a = cur[k - c], b = prev[k], cc = prev[k - c];
      const int pa = std::abs(b - cc), pb = std::abs(a - cc), pc = std::abs(a + b - 2 * cc);
      const int ab = pb < pa ? b : a;
      const int pab = pb < pa ? pb : pa;
      d[k] = static_cast<uint8_t>(cur[k] - (pc < pab ? cc : ab));
    }
    std::swap(prev, cur);
  }
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(level);
  if (!compressor) return false;
  std::vector<uint8_t> idat(libdeflate_zlib_compress_bound(compressor, filtered.size()));
  const size_t n =
      libdeflate_zlib_compress(compressor, filtered.data(), filtered.size(), idat.data(), idat.size());
  libdeflate_free_compressor(compressor);
  if (n == 0) return false;
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  png->assign(kSignature, kSignature + 8);
  uint8_t ihdr[13] = {};
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<uint8_t>(static_cast<uint32_t>(w) >> (24 - 8 * k));
    ihdr[4 + k] = static_cast<uint8_t>(static_cast<uint32_t>(h) >> (24 - 8 * k));
  }
  ihdr[8] = 8;
  ihdr[9] = c == 1 ? 0 : 2;
  PutChunk(png, "IHDR", ihdr, sizeof(ihdr));
  PutChunk(png, "IDAT", idat.data(), n);
  PutChunk(png, "IEND", nullptr, 0);
  return true;
}
bool Libdeflate1(const cv::Mat& image, std::vector<uint8_t>* png) { return EncodeLibdeflate(image, png, 1); }
bool Libdeflate6(const cv::Mat& image, std::vector<uint8_t>* png) { return EncodeLibdeflate(image, png, 6); }
#endif

// Encodes frame (range(0): scene, range(1): grey) with `encode`; the result must decode to
// the same pixels.
void RunEncoder(benchmark::State& state, Encoder encode) {
  const int scene = static_cast<int>(state.range(0));
  const bool grey = state.range(1) != 0;
  const cv::Mat& frame = Frame(scene, grey);
  std::vector<uint8_t> png;
  for (auto _ : state) {
    if (!encode(frame, &png)) {
      state.SkipWithError("encoding failed");
      return;
    }
    benchmark::DoNotOptimize(png.data());
  }
  const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  if (decoded.empty() || decoded.size() != frame.size() || decoded.type() != frame.type() ||
      cv::norm(decoded, frame, cv::NORM_INF) != 0.0) {
    state.SkipWithError("decoded pixels differ");
    return;
  }
  state.counters["bytes"] = static_cast<double>(png.size());
  state.SetLabel(std::string(scene == 0 ? "ground" : "obstacles") + (grey ? " grey" : " colour"));
}

void Frames(benchmark::internal::Benchmark* b) {
  b->ArgNames({"scene", "grey"});
  for (int scene : {0, 1}) {
    for (int grey : {0, 1}) b->Args({scene, grey});
  }
  b->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
}

void BM_PngOurs(benchmark::State& state) { RunEncoder(state, &EncodePngHuffman); }
BENCHMARK(BM_PngOurs)->Apply(Frames);

#if defined(FREEDOG_BENCH_SPNG)
void BM_PngSpngDefault(benchmark::State& state) { RunEncoder(state, &SpngDefault); }
BENCHMARK(BM_PngSpngDefault)->Apply(Frames);
void BM_PngSpngFast(benchmark::State& state) { RunEncoder(state, &SpngFast); }
BENCHMARK(BM_PngSpngFast)->Apply(Frames);
#endif

#if defined(FREEDOG_BENCH_LIBDEFLATE)
void BM_PngLibdeflate1(benchmark::State& state) { RunEncoder(state, &Libdeflate1); }
BENCHMARK(BM_PngLibdeflate1)->Apply(Frames);
void BM_PngLibdeflate6(benchmark::State& state) { RunEncoder(state, &Libdeflate6); }
BENCHMARK(BM_PngLibdeflate6)->Apply(Frames);
#endif

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
