#pragma once
/// \file
/// Member definitions of `VoxelDownsampler`, portable code (the block kernel the compiler
/// vectorises, the stretch accumulation, the hash table; see moth/sensor/voxel_downsample.hpp).
/// Included at the end of that header; not a header of its own.

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/sensor/voxel_downsample.hpp"

namespace moth {

inline void VoxelDownsampler::finish(Cloud3f& out) {
  flush_pending();
  out.resize(acc_.size());
  const double voxel = 1.0 / static_cast<double>(inv_);  // s = x · inv_, so x = s / inv_
  constexpr double kUnit = 1.0 / kFractionOne;
  for (std::size_t k = 0; k < acc_.size(); ++k) {
    const Accumulator& a = acc_[k];
    const double inv_n = kUnit / static_cast<double>(a.n);
    const auto q = [&a](int shift) {
      return static_cast<double>(static_cast<std::int64_t>((a.key >> shift) & kKeyMask) -
                                 kKeyOffset);
    };
    out[k] =
        Eigen::Vector3f(static_cast<float>((q(42) + static_cast<double>(a.fx) * inv_n) * voxel),
                        static_cast<float>((q(21) + static_cast<double>(a.fy) * inv_n) * voxel),
                        static_cast<float>((q(0) + static_cast<double>(a.fz) * inv_n) * voxel));
    keys_[a.slot] = kEmpty;  // leave the table empty for the next call, touching only used slots
  }
  last_voxels_ = acc_.size();
}

MOTH_ALWAYS_INLINE std::size_t VoxelDownsampler::acc_index(std::int32_t qx, std::int32_t qy,
                                                           std::int32_t qz) {
  const std::uint64_t key = pack(qx, qy, qz);
  CacheEntry& c = cache_[static_cast<std::size_t>((qx & 63) | ((qy & 7) << 6) | ((qz & 7) << 9))];
  if (c.key != key) {
    c.key = key;
    c.acc = static_cast<std::uint32_t>(find_or_insert(key));
  }
  return c.acc;
}

inline void VoxelDownsampler::check_block(const float* x, const float* y, const float* z,
                                          std::size_t m) const {
  for (std::size_t k = 0; k < m; ++k) {
    const float sx = x[k] * inv_, sy = y[k] * inv_, sz = z[k] * inv_;
    if (!(in_grid(sx) && in_grid(sy) && in_grid(sz)))
      out_of_grid(added_ + k, Eigen::Vector3f(x[k], y[k], z[k]), voxel_);
  }
}

MOTH_ALWAYS_INLINE void VoxelDownsampler::block_scalar(const float* x, const float* y,
                                                       const float* z, std::size_t m) {
  const float inv = inv_;
  int bad = 0;  // branch-free, vectorises
  for (std::size_t k = 0; k < m; ++k)
    bad |= int(!in_grid(x[k] * inv)) | int(!in_grid(y[k] * inv)) | int(!in_grid(z[k] * inv));
  if (bad != 0) check_block(x, y, z, m);
  // Loops the compiler vectorises (voxel indices, fractions, voxel changes), then the serial
  // prefix sums and the bit mask.
  const float* in[3] = {x, y, z};
  std::uint32_t f[3][kBlock];
  for (int c = 0; c < 3; ++c) {
    q_[c][kPad - 1] = pending_n_ != 0 ? pending_q_[c] : kNoVoxel;  // point 0 may continue it
    std::int32_t* q = q_[c] + kPad;
    std::uint32_t* fc = f[c];
    const float* v = in[c];
    for (std::size_t k = 0; k < m; ++k) {
      const float sk = v[k] * inv;
      const std::int32_t qk = floor_to_int(sk);
      q[k] = qk;
      fc[k] = fraction(sk, qk);
    }
  }
  for (int c = 0; c < 3; ++c) {
    std::uint32_t* e = e_[c];
    const std::uint32_t* fc = f[c];
    std::uint32_t sum = 0;
    e[0] = 0;
    for (std::size_t k = 0; k < m; ++k) e[k + 1] = sum += fc[k];
  }
  std::uint8_t differs[kBlock];
  const std::int32_t *qx = q_[0] + kPad, *qy = q_[1] + kPad, *qz = q_[2] + kPad;
  for (std::size_t k = 0; k < m; ++k)
    differs[k] = static_cast<std::uint8_t>((qx[k] != qx[k - 1]) | (qy[k] != qy[k - 1]) |
                                           (qz[k] != qz[k - 1]));
  std::uint64_t starts = 0;
  for (std::size_t k = 0; k < m; ++k) starts |= std::uint64_t{differs[k]} << k;
  starts_ = starts;
}

MOTH_ALWAYS_INLINE void VoxelDownsampler::add_stretches(std::size_t m) {
  std::uint64_t starts = starts_;
  const std::int32_t *qx = q_[0] + kPad, *qy = q_[1] + kPad, *qz = q_[2] + kPad;
  std::int32_t pqx = pending_q_[0], pqy = pending_q_[1], pqz = pending_q_[2];
  std::uint64_t pfx = pending_f_[0], pfy = pending_f_[1], pfz = pending_f_[2];
  std::int64_t pn = pending_n_;
  // Sums of the stretch [a, b) (uint32 differences: exact, a stretch sums < 2^30).
  const auto sum = [this](int c, std::size_t a, std::size_t b) {
    return std::uint64_t{e_[c][b] - e_[c][a]};
  };
  std::size_t a = 0;
  if ((starts & 1) == 0) {  // point 0 continues the pending stretch
    const std::size_t b = starts != 0 ? static_cast<std::size_t>(std::countr_zero(starts)) : m;
    pfx += sum(0, 0, b), pfy += sum(1, 0, b), pfz += sum(2, 0, b);
    pn += static_cast<std::int64_t>(b);
    a = b;
  } else {
    starts &= starts - 1;
  }
  // Now a = start of the next stretch (or m), starts = the starts after it.
  while (a < m) {
    if (pn != 0) add_to_voxel(pqx, pqy, pqz, pfx, pfy, pfz, pn);  // the pending one is complete
    const std::size_t b = starts != 0 ? static_cast<std::size_t>(std::countr_zero(starts)) : m;
    starts &= starts - 1;
    pqx = qx[a], pqy = qy[a], pqz = qz[a];
    pfx = sum(0, a, b), pfy = sum(1, a, b), pfz = sum(2, a, b);
    pn = static_cast<std::int64_t>(b - a);
    a = b;
  }
  pending_q_[0] = pqx, pending_q_[1] = pqy, pending_q_[2] = pqz;
  pending_f_[0] = pfx, pending_f_[1] = pfy, pending_f_[2] = pfz;
  pending_n_ = pn;
  added_ += m;
}

// Declared inline (and noinline) in the class: GCC rejects `inline` after `noinline`.
std::size_t VoxelDownsampler::find_or_insert(std::uint64_t key) {
  std::uint64_t mask = keys_.size() - 1;
  std::uint64_t slot = hash(key) & mask;
  while (keys_[slot] != key && keys_[slot] != kEmpty) slot = (slot + 1) & mask;
  if (keys_[slot] == key) return slot_acc_[slot];
  if (2 * (acc_.size() + 1) > keys_.size()) {
    rehash(2 * keys_.size());
    mask = keys_.size() - 1;
    slot = hash(key) & mask;
    while (keys_[slot] != kEmpty) slot = (slot + 1) & mask;
  }
  keys_[slot] = key;
  slot_acc_[slot] = static_cast<std::uint32_t>(acc_.size());
  acc_.push_back(Accumulator{0, 0, 0, 0, key, slot});
  return acc_.size() - 1;
}

inline void VoxelDownsampler::rehash(std::size_t capacity) {
  keys_.assign(capacity, kEmpty);
  slot_acc_.assign(capacity, 0);
  const std::uint64_t mask = capacity - 1;
  for (std::size_t k = 0; k < acc_.size(); ++k) {
    std::uint64_t slot = hash(acc_[k].key) & mask;
    while (keys_[slot] != kEmpty) slot = (slot + 1) & mask;
    keys_[slot] = acc_[k].key;
    slot_acc_[slot] = static_cast<std::uint32_t>(k);
    acc_[k].slot = slot;
  }
}

inline void VoxelDownsampler::prepare_table(std::size_t n) {
  const std::size_t want = std::bit_ceil(std::max<std::size_t>(4 * last_voxels_, 1024));
  if (keys_.size() < want || keys_.size() > 8 * want) {
    keys_.assign(want, kEmpty);
    slot_acc_.assign(want, 0);
  }
  acc_.reserve(std::min<std::size_t>(n, std::max<std::size_t>(2 * last_voxels_, 1024)));
}

[[noreturn, gnu::cold]] inline void VoxelDownsampler::out_of_grid(std::size_t i,
                                                                  const Eigen::Vector3f& p,
                                                                  float voxel_size) {
  raise_invalid("voxel_centroid_downsample: point ", i, " = (", p.x(), ", ", p.y(), ", ", p.z(),
                ") is non-finite or beyond ", kMaxVoxelIndex, " voxels of ", voxel_size,
                " m from the origin");
}

}  // namespace moth
