#include "datasets/png_file.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numeric>
#include <queue>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace freedog {
namespace {

// CRC-32 of PNG chunks, slicing by 8: a byte-wise table would cost ~2 ms per frame alone.
struct Crc32Tables {
  uint32_t t[8][256];
  Crc32Tables() {
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][n] = c;
    }
    for (uint32_t n = 0; n < 256; ++n) {
      for (int k = 1; k < 8; ++k) t[k][n] = (t[k - 1][n] >> 8) ^ t[0][t[k - 1][n] & 0xFF];
    }
  }
};

uint32_t Crc32(uint32_t crc, const uint8_t* p, size_t n) {
  static const Crc32Tables tables;
  const auto& t = tables.t;
  uint32_t c = ~crc;
  while (n >= 8) {
    uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;  // little-endian hosts (x86, ARM): the memcpy'd words are in stream order
    c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
        t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) c = t[0][(c ^ *p++) & 0xFF] ^ (c >> 8);
  return ~c;
}

// Adler-32 of the zlib stream; the modulo is deferred over 5552-byte runs (the longest that
// cannot overflow 32 bits).
uint32_t Adler32(const uint8_t* p, size_t n) {
  uint32_t a = 1, b = 0;
  while (n > 0) {
    const size_t run = std::min<size_t>(n, 5552);
    for (size_t i = 0; i < run; ++i) {
      a += p[i];
      b += a;
    }
    a %= 65521;
    b %= 65521;
    p += run;
    n -= run;
  }
  return (b << 16) | a;
}

// LSB-first bit packer of deflate into a buffer with room reserved by the caller (a
// std::vector resize per word cost as much as the encoding itself).
class BitWriter {
 public:
  explicit BitWriter(uint8_t* out) : out_(out) {}
  void Put(uint32_t bits, int n) { PutFast(bits, n); }
  // Up to 56 - 7 = 49 bits without a branch: the whole bytes of the accumulator are stored
  // with one unaligned 8-byte write first (needs 8 bytes of slack in the buffer).
  void PutFast(uint64_t bits, int n) {
    std::memcpy(out_, &acc_, 8);  // little-endian hosts: bytes in stream order
    out_ += count_ >> 3;
    acc_ >>= count_ & ~7;
    count_ &= 7;
    acc_ |= bits << count_;
    count_ += n;
  }
  // Pads to a byte boundary; returns the end of the output.
  uint8_t* Flush() {
    while (count_ > 0) {
      *out_++ = static_cast<uint8_t>(acc_);
      acc_ >>= 8;
      count_ -= 8;
    }
    count_ = 0;
    acc_ = 0;
    return out_;
  }

 private:
  uint8_t* out_;
  uint64_t acc_ = 0;
  int count_ = 0;
};

constexpr int kNumLiterals = 257;  // bytes 0..255 and end-of-block
constexpr int kMaxCodeLength = 15;

// Huffman code lengths of `freq` (>= 2 used symbols), limited to kMaxCodeLength the way
// zlib does (overflowing leaves are pushed down, then lengths are redealt by frequency).
void CodeLengths(const std::array<uint32_t, kNumLiterals>& freq, std::array<uint8_t, kNumLiterals>* lengths) {
  struct Node {
    uint64_t weight;
    int left, right;
  };
  std::vector<Node> nodes;
  nodes.reserve(2 * kNumLiterals);
  using Entry = std::pair<uint64_t, int>;  // (weight, node), ties broken by node index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (int s = 0; s < kNumLiterals; ++s) {
    if (freq[s] == 0) continue;
    heap.push({freq[s], static_cast<int>(nodes.size())});
    nodes.push_back({freq[s], -1, s});  // leaf: right holds the symbol
  }
  while (heap.size() > 1) {
    const Entry a = heap.top();
    heap.pop();
    const Entry b = heap.top();
    heap.pop();
    heap.push({a.first + b.first, static_cast<int>(nodes.size())});
    nodes.push_back({a.first + b.first, a.second, b.second});
  }
  // Depths of the leaves.
  lengths->fill(0);
  std::vector<int> depth(nodes.size(), 0);
  std::array<int, 64> count{};
  for (int i = static_cast<int>(nodes.size()) - 1; i >= 0; --i) {
    if (nodes[i].left >= 0) {
      depth[nodes[i].left] = depth[i] + 1;
      depth[nodes[i].right] = depth[i] + 1;
    } else {
      ++count[std::min(depth[i], 63)];
    }
  }
  // Length limiting (zlib's gen_bitlen): clamp, then restore the Kraft equality by moving a
  // leaf from a shorter level down for every two overflowing ones.
  int overflow = 0;
  for (int l = kMaxCodeLength + 1; l < 64; ++l) {
    overflow += count[l];
    count[kMaxCodeLength] += count[l];
    count[l] = 0;
  }
  // Kraft sum in units of 2^-15 must be exactly 2^15.
  auto kraft = [&]() {
    uint64_t k = 0;
    for (int l = 1; l <= kMaxCodeLength; ++l) k += static_cast<uint64_t>(count[l]) << (kMaxCodeLength - l);
    return k;
  };
  if (overflow > 0) {
    while (kraft() > (1u << kMaxCodeLength)) {
      int l = kMaxCodeLength - 1;
      while (count[l] == 0) --l;
      --count[l];
      count[l + 1] += 2;
      --count[kMaxCodeLength];
    }
  }
  // Deal the lengths out: most frequent symbols get the shortest codes.
  std::vector<int> symbols;
  for (int s = 0; s < kNumLiterals; ++s) {
    if (freq[s] > 0) symbols.push_back(s);
  }
  std::stable_sort(symbols.begin(), symbols.end(), [&](int a, int b) { return freq[a] > freq[b]; });
  size_t k = 0;
  for (int l = 1; l <= kMaxCodeLength; ++l) {
    for (int c = 0; c < count[l]; ++c) (*lengths)[symbols[k++]] = static_cast<uint8_t>(l);
  }
}

uint32_t ReverseBits(uint32_t code, int n) {
  uint32_t r = 0;
  for (int i = 0; i < n; ++i) r |= ((code >> i) & 1u) << (n - 1 - i);
  return r;
}

// Canonical codes (bit-reversed for LSB-first output) of `lengths`.
void CanonicalCodes(const std::array<uint8_t, kNumLiterals>& lengths,
                    std::array<uint32_t, kNumLiterals>* codes) {
  std::array<uint32_t, kMaxCodeLength + 2> count{}, next{};
  for (uint8_t l : lengths) ++count[l];
  count[0] = 0;
  uint32_t code = 0;
  for (int l = 1; l <= kMaxCodeLength; ++l) {
    code = (code + count[l - 1]) << 1;
    next[l] = code;
  }
  for (int s = 0; s < kNumLiterals; ++s) {
    const int l = lengths[s];
    (*codes)[s] = l > 0 ? ReverseBits(next[l]++, l) : 0;
  }
}

// One dynamic-Huffman deflate block of literals only (no string matching, like zlib's
// Z_HUFFMAN_ONLY). The code lengths are sent with a flat 4-bit code-length code: 130 bytes
// per block, negligible against blocks of tens of kilobytes, and no second Huffman tree.
void DeflateHuffmanBlock(const uint8_t* data, size_t n, bool last, BitWriter* bits) {
  std::array<uint32_t, kNumLiterals> freq{};
  // Four histograms break the store-to-load dependency on repeated bytes.
  std::array<std::array<uint32_t, 256>, 4> h{};
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    ++h[0][data[i]];
    ++h[1][data[i + 1]];
    ++h[2][data[i + 2]];
    ++h[3][data[i + 3]];
  }
  for (; i < n; ++i) ++h[0][data[i]];
  for (int s = 0; s < 256; ++s) freq[s] = h[0][s] + h[1][s] + h[2][s] + h[3][s];
  freq[256] = 1;
  // A Huffman code needs two symbols; a block of one repeated byte gets a dummy second one.
  if (std::count_if(freq.begin(), freq.end(), [](uint32_t f) { return f > 0; }) < 2)
    freq[freq[0] ? 1 : 0] = 1;
  std::array<uint8_t, kNumLiterals> lengths;
  CodeLengths(freq, &lengths);
  std::array<uint32_t, kNumLiterals> codes;
  CanonicalCodes(lengths, &codes);

  bits->Put(last ? 1 : 0, 1);
  bits->Put(2, 2);   // dynamic Huffman
  bits->Put(0, 5);   // HLIT: 257 literal/length codes
  bits->Put(0, 5);   // HDIST: 1 distance code
  bits->Put(15, 4);  // HCLEN: 19 code-length codes
  // Code-length code: lengths 0..15 all 4 bits long (a complete code), 16..18 unused.
  static const int kOrder[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
  for (int s : kOrder) bits->Put(s >= 16 ? 0 : 4, 3);
  for (int s = 0; s < kNumLiterals; ++s) bits->Put(ReverseBits(lengths[s], 4), 4);
  // The single (unused) distance code has length 1, the one incomplete code inflate accepts.
  bits->Put(ReverseBits(1, 4), 4);

  // Three codes of <= 15 bits per store, code and length from one table.
  std::array<uint32_t, kNumLiterals> entry;
  for (int s = 0; s < kNumLiterals; ++s) entry[s] = codes[s] | static_cast<uint32_t>(lengths[s]) << 16;
  bits->PutFast(0, 0);
  for (i = 0; i + 3 <= n; i += 3) {
    const uint32_t e0 = entry[data[i]], e1 = entry[data[i + 1]], e2 = entry[data[i + 2]];
    const int l0 = e0 >> 16, l1 = e1 >> 16, l2 = e2 >> 16;
    const uint64_t word = (e0 & 0xFFFF) | static_cast<uint64_t>(e1 & 0xFFFF) << l0 |
                          static_cast<uint64_t>(e2 & 0xFFFF) << (l0 + l1);
    bits->PutFast(word, l0 + l1 + l2);
  }
  for (; i < n; ++i) bits->PutFast(entry[data[i]] & 0xFFFF, entry[data[i]] >> 16);
  bits->PutFast(codes[256], lengths[256]);
}

void PutU32(std::vector<uint8_t>* out, uint32_t v) {
  out->push_back(static_cast<uint8_t>(v >> 24));
  out->push_back(static_cast<uint8_t>(v >> 16));
  out->push_back(static_cast<uint8_t>(v >> 8));
  out->push_back(static_cast<uint8_t>(v));
}

void PutChunk(std::vector<uint8_t>* out, const char type[4], const uint8_t* data, size_t n) {
  PutU32(out, static_cast<uint32_t>(n));
  const size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data, data + n);
  PutU32(out, Crc32(0, out->data() + start, n + 4));
}

// The filtered scanlines (filter byte + bytes) of an 8-bit image in PNG channel order
// (BGR -> RGB, BGRA -> RGBA). Every row uses the Paeth filter instead of libpng's per-row
// search over all five filters: one filter pass instead of five; the sim's 640x480 frames
// come out ~3 % larger than OpenCV's (406 KB against 392 KB for the ground scene).
void FilterRows(const cv::Mat& image, std::vector<uint8_t>* out) {
  const int w = image.cols, h = image.rows, c = image.channels();
  const size_t stride = static_cast<size_t>(w) * c;
  out->resize((stride + 1) * h);
  std::vector<uint8_t> rows(2 * stride, 0);
  uint8_t* prev = rows.data();
  uint8_t* cur = rows.data() + stride;
  for (int v = 0; v < h; ++v) {
    const uint8_t* src = image.ptr<uint8_t>(v);
    if (c >= 3) {
      for (int u = 0; u < w; ++u) {
        cur[u * c + 0] = src[u * c + 2];
        cur[u * c + 1] = src[u * c + 1];
        cur[u * c + 2] = src[u * c + 0];
        if (c == 4) cur[u * c + 3] = src[u * c + 3];
      }
    } else {
      std::memcpy(cur, src, stride);
    }
    uint8_t* __restrict d = out->data() + (stride + 1) * v;
    d[0] = 4;  // Paeth
    ++d;
    for (int k = 0; k < c; ++k) d[k] = static_cast<uint8_t>(cur[k] - prev[k]);  // left = up-left = 0
    for (size_t k = c; k < stride; ++k) {
      const int a = cur[k - c], b = prev[k], cc = prev[k - c];
      const int pa = std::abs(b - cc), pb = std::abs(a - cc), pc = std::abs(a + b - 2 * cc);
      // Branch-free selection (noise makes the choice unpredictable).
      const int ab = pb < pa ? b : a;
      const int pab = pb < pa ? pb : pa;
      const int pred = pc < pab ? cc : ab;
      d[k] = static_cast<uint8_t>(cur[k] - pred);
    }
    std::swap(prev, cur);
  }
}

bool EncodePng(const cv::Mat& image, std::vector<uint8_t>* png) {
  const int c = image.channels();
  std::vector<uint8_t> filtered;
  FilterRows(image, &filtered);

  const size_t row_bytes = static_cast<size_t>(image.cols) * c + 1;
  const size_t rows_per_block = std::max<size_t>(1, (32768 + row_bytes - 1) / row_bytes);
  const size_t block_bytes = rows_per_block * row_bytes;
  // Room for the worst case: 15 bits per byte plus a 140-byte header per block.
  std::vector<uint8_t> idat(2 + 2 * filtered.size() + 160 * (filtered.size() / block_bytes + 1) + 16);
  idat[0] = 0x78;  // zlib: deflate, 32 KB window
  idat[1] = 0x01;  // no dictionary, fastest level; (0x78 << 8 | 0x01) % 31 == 0
  BitWriter bits(idat.data() + 2);
  // Blocks of whole rows, >= 32 KB each: the codes follow the statistics of image bands
  // (sky, ground) at 0.4 % header overhead.
  for (size_t start = 0; start < filtered.size(); start += block_bytes) {
    const size_t n = std::min(block_bytes, filtered.size() - start);
    DeflateHuffmanBlock(filtered.data() + start, n, start + n == filtered.size(), &bits);
  }
  idat.resize(bits.Flush() - idat.data());
  PutU32(&idat, Adler32(filtered.data(), filtered.size()));

  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  png->assign(kSignature, kSignature + 8);
  uint8_t ihdr[13];
  const uint32_t w = static_cast<uint32_t>(image.cols), h = static_cast<uint32_t>(image.rows);
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<uint8_t>(w >> (24 - 8 * k));
    ihdr[4 + k] = static_cast<uint8_t>(h >> (24 - 8 * k));
  }
  ihdr[8] = 8;                              // bit depth
  ihdr[9] = c == 1 ? 0 : (c == 3 ? 2 : 6);  // grey, RGB, RGBA
  ihdr[10] = ihdr[11] = ihdr[12] = 0;       // deflate, adaptive filters, no interlace
  PutChunk(png, "IHDR", ihdr, sizeof(ihdr));
  PutChunk(png, "IDAT", idat.data(), idat.size());
  PutChunk(png, "IEND", nullptr, 0);
  return true;
}

}  // namespace

bool EncodePngHuffman(const cv::Mat& image, std::vector<uint8_t>* png) {
  if (image.empty() || image.depth() != CV_8U || image.dims != 2 ||
      !(image.channels() == 1 || image.channels() == 3 || image.channels() == 4)) {
    return false;
  }
  return EncodePng(image, png);
}

bool WritePngFile(const std::string& path, const cv::Mat& image) {
  std::vector<uint8_t> png;
  if (EncodePngHuffman(image, &png)) {
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
    if (!f) return false;
    if (std::fwrite(png.data(), 1, png.size(), f.get()) != png.size()) return false;
    return std::fclose(f.release()) == 0;
  }
  // Other depths (16-bit images): OpenCV's encoder, Huffman-only as well.
  static const std::vector<int> kParams = {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  try {
    return cv::imwrite(path, image, kParams);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace freedog
