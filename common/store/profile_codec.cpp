#include "store/profile_codec.hpp"

#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>

namespace pam::store {

namespace {

constexpr char kMagic[4] = {'P', 'A', 'M', 'Z'};
constexpr std::uint8_t kVersion = 2;
constexpr std::size_t kPlanes = 8;
constexpr std::size_t kHeader = 4 + 1 + 1 + 4 + 8;
constexpr std::size_t kRecord = 1 + 8;
constexpr std::size_t kPrefix = kHeader + kPlanes * kRecord;
enum : std::uint8_t { kStored = 0, kZstd = 1 };

void put(std::uint8_t* p, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::uint64_t zigzag(std::uint64_t r) { return (r << 1) ^ (0 - (r >> 63)); }
std::uint64_t unzigzag(std::uint64_t z) { return (z >> 1) ^ (0 - (z & 1)); }

// Runs job(i, worker) for i in [0, n) on `threads` threads (1 or 2; the caller's is worker 0).
template <class F>
void parallel(std::size_t n, int threads, F job) {
  std::atomic<std::size_t> next{0};
  auto work = [&](int worker) {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) job(i, worker);
  };
  if (threads <= 1) return work(0);
  std::thread helper(work, 1);
  work(0);
  helper.join();
}

// The residual of value bits b given the two before it in its column (profile_codec.hpp).
std::uint64_t residual(Transform t, std::uint64_t b, std::uint64_t b1, std::uint64_t b2) {
  switch (t) {
    case Transform::Xor: return b ^ b1;
    case Transform::Delta: return zigzag(b - b1);
    case Transform::Delta2: return zigzag(b - (2 * b1 - b2));
  }
  return 0;
}
std::uint64_t restore(Transform t, std::uint64_t r, std::uint64_t b1, std::uint64_t b2) {
  switch (t) {
    case Transform::Xor: return r ^ b1;
    case Transform::Delta: return unzigzag(r) + b1;
    case Transform::Delta2: return unzigzag(r) + (2 * b1 - b2);
  }
  return 0;
}

void check_shape(std::size_t count, std::size_t width) {
  if (width == 0 || count % width != 0)
    throw CodecError("profile codec: " + std::to_string(count) + " values are not rows of " + std::to_string(width));
}

}  // namespace

namespace {

// Columns [first, last): row by row as the data lie, the state of each column aside.
void transform_columns(std::uint8_t* planes, const double* data, std::size_t count, std::size_t width, Transform t,
                       std::size_t first, std::size_t last) {
  const std::size_t samples = count / width;
  std::vector<std::uint64_t> b1(width, 0), b2(width, 0);
  for (std::size_t s = 0; s < samples; ++s) {
    for (std::size_t c = first; c < last; ++c) {
      std::uint64_t b;
      std::memcpy(&b, data + s * width + c, 8);
      const std::uint64_t r = residual(t, b, b1[c], b2[c]);
      b2[c] = b1[c];
      b1[c] = b;
      const std::size_t k = c * samples + s;  // column-major position
      for (std::size_t p = 0; p < kPlanes; ++p) planes[p * count + k] = static_cast<std::uint8_t>(r >> (8 * p));
    }
  }
}

void transform_into(std::uint8_t* planes, const double* data, std::size_t count, std::size_t width, Transform t,
                    int threads) {
  if (threads <= 1 || width < 2) return transform_columns(planes, data, count, width, t, 0, width);
  const std::size_t half = width / 2;  // the two halves of the columns write apart
  parallel(2, 2, [&](std::size_t i, int) {
    transform_columns(planes, data, count, width, t, i == 0 ? 0 : half, i == 0 ? half : width);
  });
}

// Whether a plane looks like noise (order-0 entropy of 16 slices of 4 KiB spread over it above
// 7.95 bits a byte): zstd would spend its time on it only to store it as it is. Either way the
// plane comes back as it was; this only decides how fast.
bool looks_like_noise(const std::uint8_t* p, std::size_t n) {
  constexpr std::size_t kSlice = 4096, kSlices = 16;
  if (n < kSlice * kSlices * 4) return false;
  std::size_t h[256] = {};
  for (std::size_t j = 0; j < kSlices; ++j)
    for (std::size_t i = 0; i < kSlice; ++i) ++h[p[j * (n / kSlices) + i]];
  const std::size_t m = kSlice * kSlices;
  double e = 0;
  for (const std::size_t c : h)
    if (c) {
      const double q = static_cast<double>(c) / static_cast<double>(m);
      e -= q * std::log2(q);
    }
  return e > 7.95;
}

}  // namespace

std::vector<std::uint8_t> transform_planes(const double* data, std::size_t count, std::size_t width, Transform t) {
  check_shape(count, width);
  std::vector<std::uint8_t> planes(count * kPlanes);
  transform_into(planes.data(), data, count, width, t, 1);
  return planes;
}

ProfileEncoder::ProfileEncoder(CodecOptions o) : o_(o) {
  if (o_.level < 1 || o_.level > 19)
    throw CodecError("profile codec: zstd level " + std::to_string(o_.level) + " is not 1..19");
  for (auto& c : cctx_) {
    c = ZSTD_createCCtx();
    if (!c) throw CodecError("profile codec: zstd: out of memory");
  }
}

ProfileEncoder::~ProfileEncoder() {
  for (auto* c : cctx_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(c));
}

std::vector<std::uint8_t> encode_profile(const double* data, std::size_t count, std::size_t width,
                                         const CodecOptions& o) {
  ProfileEncoder e(o);
  return e.encode(data, count, width);
}

const std::vector<std::uint8_t>& ProfileEncoder::encode(const double* data, std::size_t count, std::size_t width) {
  check_shape(count, width);
  planes_.resize(count * kPlanes);  // kept: no fresh pages from the second profile on
  const int threads = count * 8 < (1u << 20) ? 1 : o_.threads;
  transform_into(planes_.data(), data, count, width, o_.transform, threads);
  // Each plane compressed into its own slot of the output, then the slots closed up.
  const std::size_t bound = ZSTD_compressBound(count);
  out_.resize(kPrefix + kPlanes * bound);
  std::uint8_t mode[kPlanes];
  std::size_t size[kPlanes];
  std::string error[kPlanes];
  parallel(kPlanes, threads, [&](std::size_t p, int worker) {
    std::uint8_t* slot = out_.data() + kPrefix + p * bound;
    const std::uint8_t* plane = planes_.data() + p * count;
    if (looks_like_noise(plane, count)) {
      mode[p] = kStored;
      size[p] = count;
      std::memcpy(slot, plane, count);
      return;
    }
    const std::size_t z =
        ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(cctx_[worker]), slot, bound, plane, count, o_.level);
    if (ZSTD_isError(z)) {
      error[p] = ZSTD_getErrorName(z);
      return;
    }
    if (z < count) {
      mode[p] = kZstd;
      size[p] = z;
    } else {  // noise: zstd cannot shrink it
      mode[p] = kStored;
      size[p] = count;
      std::memcpy(slot, plane, count);
    }
  });
  for (const auto& e : error)
    if (!e.empty()) throw CodecError("profile codec: zstd: " + e);
  std::memcpy(out_.data(), kMagic, 4);
  out_[4] = kVersion;
  out_[5] = static_cast<std::uint8_t>(o_.transform);
  put(out_.data() + 6, width, 4);
  put(out_.data() + 10, count, 8);
  std::size_t end = kPrefix;
  for (std::size_t p = 0; p < kPlanes; ++p) {
    out_[kHeader + p * kRecord] = mode[p];
    put(out_.data() + kHeader + p * kRecord + 1, size[p], 8);
    std::memmove(out_.data() + end, out_.data() + kPrefix + p * bound, size[p]);
    end += size[p];
  }
  out_.resize(end);  // the capacity stays for the next profile
  return out_;
}

std::vector<double> decode_profile(const std::uint8_t* bytes, std::size_t n, std::size_t expected_count) {
  if (n < kPrefix || std::memcmp(bytes, kMagic, 4) != 0)
    throw CodecError("profile codec: not an encoded profile (no PAMZ header)");
  if (bytes[4] != kVersion) throw CodecError("profile codec: version " + std::to_string(bytes[4]) + " is not known");
  if (bytes[5] > static_cast<std::uint8_t>(Transform::Delta2))
    throw CodecError("profile codec: transform " + std::to_string(bytes[5]) + " is not known");
  const auto t = static_cast<Transform>(bytes[5]);
  const std::size_t width = get(bytes + 6, 4), count = get(bytes + 10, 8);
  if (width == 0 || count % width != 0 || count > (std::size_t{1} << 32))
    throw CodecError("profile codec: a header of " + std::to_string(count) + " values of width " +
                     std::to_string(width));
  if (count != expected_count)
    throw CodecError("profile codec: the header declares " + std::to_string(count) + " values, the lineage holds " +
                     std::to_string(expected_count));
  std::size_t offset[kPlanes], end = kPrefix;
  for (std::size_t p = 0; p < kPlanes; ++p) {
    const std::uint8_t m = bytes[kHeader + p * kRecord];
    const std::uint64_t z = get(bytes + kHeader + p * kRecord + 1, 8);
    if (m > kZstd || (m == kStored && z != count) || z > n)
      throw CodecError("profile codec: plane " + std::to_string(p) + " has a bad record");
    offset[p] = end;
    end += z;
    if (end > n) throw CodecError("profile codec: cut short in plane " + std::to_string(p));
  }
  if (end != n) throw CodecError("profile codec: " + std::to_string(n - end) + " bytes after the last plane");
  for (std::size_t p = 0; p < kPlanes; ++p) {  // before the planes are allocated
    const std::size_t z = (p + 1 < kPlanes ? offset[p + 1] : end) - offset[p];
    if (bytes[kHeader + p * kRecord] == kZstd && ZSTD_getFrameContentSize(bytes + offset[p], z) != count)
      throw CodecError("profile codec: plane " + std::to_string(p) + " does not decode: its frame does not hold " +
                       std::to_string(count) + " bytes");
  }
  std::vector<std::uint8_t> planes(count * kPlanes);
  std::string error[kPlanes];
  parallel(kPlanes, count * 8 < (1u << 20) ? 1 : 2, [&](std::size_t p, int) {
    const std::uint8_t* src = bytes + offset[p];
    const std::size_t z = (p + 1 < kPlanes ? offset[p + 1] : end) - offset[p];
    if (bytes[kHeader + p * kRecord] == kStored) {
      std::memcpy(planes.data() + p * count, src, count);
      return;
    }
    const std::size_t got = ZSTD_decompress(planes.data() + p * count, count, src, z);
    if (ZSTD_isError(got) || got != count) error[p] = ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short";
  });
  for (std::size_t p = 0; p < kPlanes; ++p)
    if (!error[p].empty())
      throw CodecError("profile codec: plane " + std::to_string(p) + " does not decode: " + error[p]);
  const std::size_t samples = count / width;
  std::vector<double> data(count);
  std::vector<std::uint64_t> b1(width, 0), b2(width, 0);
  for (std::size_t s = 0; s < samples; ++s) {
    for (std::size_t c = 0; c < width; ++c) {
      const std::size_t k = c * samples + s;
      std::uint64_t r = 0;
      for (std::size_t p = 0; p < kPlanes; ++p) r |= static_cast<std::uint64_t>(planes[p * count + k]) << (8 * p);
      const std::uint64_t b = restore(t, r, b1[c], b2[c]);
      b2[c] = b1[c];
      b1[c] = b;
      std::memcpy(data.data() + s * width + c, &b, 8);
    }
  }
  return data;
}

}  // namespace pam::store
