#pragma once
/// \file
/// The grid behind moth's point clusterers (not a public header): points hashed into cubic cells
/// of edge tolerance/√3, so that all points of one cell are within the tolerance of each other
/// and a cell is one node of the connectivity graph; two cells are joined when some pair of
/// their points is within the tolerance (early exit, skipped when already joined). Exact: the
/// components equal those of the point graph "distance ≤ tolerance".

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/segment/impl/finite_points.hpp"
#include "moth/segment/point_clusterer.hpp"

namespace moth::detail {

/// Disjoint sets with path halving and union by index (the smaller root wins: deterministic).
class UnionFind {
 public:
  void reset(std::size_t n) {
    parent_.resize(n);
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  /// Joins the sets of a and b; false when they were already one.
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

/// Cell coordinates are limited to ±2²⁰ so that three fit one 64-bit key.
inline constexpr std::int64_t kMaxCellCoord = (std::int64_t{1} << 20) - 3;

[[nodiscard]] inline std::uint64_t cell_key(std::int32_t x, std::int32_t y, std::int32_t z) {
  constexpr std::uint64_t kBias = std::uint64_t{1} << 20;
  return ((static_cast<std::uint64_t>(x) + kBias) << 42) |
         ((static_cast<std::uint64_t>(y) + kBias) << 21) | (static_cast<std::uint64_t>(z) + kBias);
}

/// Key of the column (x, y): y in the low bits, which `CellTable` keeps in order.
[[nodiscard]] inline std::uint64_t column_key(std::int32_t x, std::int32_t y) {
  return cell_key(0, x, y);
}

/// Open-addressing hash map from cell key to cell id (linear probing, power-of-two capacity).
class CellTable {
 public:
  void reset(std::size_t expected) {
    std::size_t cap = 16;
    shift_ = 60;
    while (cap < 2 * expected) cap <<= 1, --shift_;
    keys_.assign(cap, kEmpty);
    ids_.assign(cap, -1);
    mask_ = cap - 1;
  }
  /// The id of `key`, inserting `next` when absent; `inserted` tells which.
  std::int32_t get_or_insert(std::uint64_t key, std::int32_t next, bool& inserted) {
    std::size_t h = slot(key);
    while (keys_[h] != kEmpty) {
      if (keys_[h] == key) return inserted = false, ids_[h];
      h = (h + 1) & mask_;
    }
    keys_[h] = key;
    ids_[h] = next;
    inserted = true;
    return next;
  }
  [[nodiscard]] std::int32_t find(std::uint64_t key) const {
    std::size_t h = slot(key);
    while (keys_[h] != kEmpty) {
      if (keys_[h] == key) return ids_[h];
      h = (h + 1) & mask_;
    }
    return -1;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  [[nodiscard]] std::size_t slot(std::uint64_t key) const {
    // Fibonacci hashing of the high coordinates (top bits of the product: they depend on every
    // bit), plus the lowest coordinate unhashed: keys differing only there land in neighbouring
    // slots, so the lookups of neighbouring cells or columns share cache lines.
    const std::uint64_t high = key >> 21, low = key & ((std::uint64_t{1} << 21) - 1);
    return static_cast<std::size_t>(((high * 0x9E3779B97F4A7C15ull) >> shift_) + low) & mask_;
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> ids_;
  std::size_t mask_ = 0;
  int shift_ = 60;
};

/// The points of one tolerance, bucketed by cell. Cells get global ids `base + local id` so that
/// several grids (the adaptive clusterer's slices) share one `UnionFind`.
class CellGrid {
 public:
  /// Buckets `members` (indices into `pts`) at `tolerance` (m, > 0). Cells are numbered column
  /// by column ((x, y) groups), by z within a column, so that neighbour walks read memory in
  /// order.
  void build(const std::vector<Eigen::Vector3f>& pts, std::span<const std::uint32_t> members,
             float tolerance, std::uint32_t base) {
    tol2_ = tolerance * tolerance;
    // A hair under tolerance/√3 keeps "same cell ⇒ within tolerance" true after rounding.
    inv_cell_ = 1.0f / (tolerance * 0.57732f);
    base_ = base;
    // 1. Provisional cell ids in order of first appearance.
    table_.reset(members.size());
    std::vector<Eigen::Vector3i> first_coords;
    std::vector<std::int32_t> cell_of(members.size());
    for (std::size_t k = 0; k < members.size(); ++k) {
      const Eigen::Vector3i c = coord(pts[members[k]]);
      bool inserted = false;
      cell_of[k] = table_.get_or_insert(cell_key(c.x(), c.y(), c.z()),
                                        static_cast<std::int32_t>(first_coords.size()), inserted);
      if (inserted) first_coords.push_back(c);
    }
    const std::size_t n_cells = first_coords.size();
    // 2. Columns, and the final cell order: by column, then z.
    columns_.reset(n_cells);
    std::vector<std::int32_t> column_of(n_cells);
    std::vector<std::uint32_t> column_count;
    for (std::size_t c = 0; c < n_cells; ++c) {
      bool inserted = false;
      column_of[c] =
          columns_.get_or_insert(column_key(first_coords[c].x(), first_coords[c].y()),
                                 static_cast<std::int32_t>(column_count.size()), inserted);
      if (inserted) column_count.push_back(0);
      ++column_count[static_cast<std::size_t>(column_of[c])];
    }
    column_start_.assign(column_count.size() + 1, 0);
    for (std::size_t k = 0; k < column_count.size(); ++k) {
      column_start_[k + 1] = column_start_[k] + column_count[k];
    }
    std::vector<std::uint32_t> order(n_cells);  // final id → provisional id
    std::vector<std::uint32_t> cfill(column_start_.begin(), column_start_.end() - 1);
    for (std::size_t c = 0; c < n_cells; ++c) {
      order[cfill[static_cast<std::size_t>(column_of[c])]++] = static_cast<std::uint32_t>(c);
    }
    for (std::size_t k = 0; k + 1 < column_start_.size(); ++k) {
      std::sort(order.begin() + column_start_[k], order.begin() + column_start_[k + 1],
                [&](std::uint32_t a, std::uint32_t b) {
                  return first_coords[a].z() < first_coords[b].z();
                });
    }
    std::vector<std::uint32_t> rank(n_cells);  // provisional id → final id
    coords_.resize(n_cells);
    for (std::size_t c = 0; c < n_cells; ++c) {
      rank[order[c]] = static_cast<std::uint32_t>(c);
      coords_[c] = first_coords[order[c]];
    }
    column_xy_.resize(column_count.size());
    for (std::size_t k = 0; k < column_count.size(); ++k) {
      column_xy_[k] = {coords_[column_start_[k]].x(), coords_[column_start_[k]].y()};
    }
    // 3. Points bucketed by final cell id, with each cell's box.
    std::vector<std::uint32_t> counts(n_cells, 0);
    for (std::size_t k = 0; k < members.size(); ++k) {
      cell_of[k] = static_cast<std::int32_t>(rank[static_cast<std::size_t>(cell_of[k])]);
      ++counts[static_cast<std::size_t>(cell_of[k])];
    }
    start_.assign(n_cells + 1, 0);
    for (std::size_t c = 0; c < n_cells; ++c) start_[c + 1] = start_[c] + counts[c];
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    sorted_.resize(members.size());
    lo_.assign(n_cells, Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()));
    hi_.assign(n_cells, Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity()));
    for (std::size_t k = 0; k < members.size(); ++k) {
      const auto c = static_cast<std::size_t>(cell_of[k]);
      const Eigen::Vector3f& p = pts[members[k]];
      sorted_[fill[c]++] = p;
      lo_[c] = lo_[c].cwiseMin(p);
      hi_[c] = hi_[c].cwiseMax(p);
    }
    cell_of_member_ = std::move(cell_of);
  }

  [[nodiscard]] std::size_t cells() const noexcept { return coords_.size(); }
  [[nodiscard]] std::uint32_t base() const noexcept { return base_; }
  /// Global cell id of the k-th member passed to `build`.
  [[nodiscard]] std::uint32_t member_cell(std::size_t k) const {
    return base_ + static_cast<std::uint32_t>(cell_of_member_[k]);
  }

  /// Joins the cells of this grid that hold a pair of points within the tolerance: for each
  /// column and each of its 13 neighbour columns in [−2, 2]² (half of them, itself included),
  /// the two z-sorted cell lists are walked with a window of ±2 cells. Offsets within one cell
  /// on every axis go first: they join most cells, and the farther ones are then mostly skipped
  /// because both cells already share a root.
  void connect(UnionFind& uf) const {
    // Before the far pass: the root shared by all cells of a column, or kMixed. Sets only ever
    // merge, so two columns with one shared root here need no far checks at all.
    constexpr std::uint32_t kMixed = ~std::uint32_t{0};
    std::vector<std::uint32_t> column_root;
    for (const bool near : {true, false}) {
      if (!near) {
        column_root.resize(column_xy_.size());
        for (std::size_t c = 0; c < column_xy_.size(); ++c) {
          std::uint32_t r = uf.find(base_ + column_start_[c]);
          for (std::uint32_t k = column_start_[c] + 1; k < column_start_[c + 1] && r != kMixed;
               ++k) {
            if (uf.find(base_ + k) != r) r = kMixed;
          }
          column_root[c] = r;
        }
      }
      for (std::size_t ca = 0; ca < column_xy_.size(); ++ca) {
        for (int dx = 0; dx <= 2; ++dx) {
          for (int dy = -2; dy <= 2; ++dy) {
            if (dx == 0 && dy < 0) continue;
            const bool same = dx == 0 && dy == 0;
            const bool near_column = dx <= 1 && dy >= -1 && dy <= 1;
            if (near && !near_column) continue;  // the near pass needs only the 3 × 3 columns
            const std::int32_t cb =
                same ? static_cast<std::int32_t>(ca)
                     : columns_.find(column_key(column_xy_[ca][0] + dx, column_xy_[ca][1] + dy));
            if (cb < 0) continue;
            if (!near && column_root[ca] != kMixed &&
                column_root[ca] == column_root[static_cast<std::size_t>(cb)]) {
              continue;
            }
            join_columns(ca, static_cast<std::size_t>(cb), same, near, near_column, uf);
          }
        }
      }
    }
  }

  /// Joins global cell `cell_of_p` with every cell of this grid holding a point within this
  /// grid's tolerance of `p`.
  void connect_point(const Eigen::Vector3f& p, std::uint32_t cell_of_p, UnionFind& uf) const {
    if (coords_.empty()) return;
    const Eigen::Vector3i c = coord(p);
    for (int dx = -2; dx <= 2; ++dx) {
      for (int dy = -2; dy <= 2; ++dy) {
        const std::int32_t col = columns_.find(column_key(c.x() + dx, c.y() + dy));
        if (col < 0) continue;
        for (std::uint32_t k = column_start_[static_cast<std::size_t>(col)];
             k < column_start_[static_cast<std::size_t>(col) + 1]; ++k) {
          const std::uint32_t b = k;
          const int dz = coords_[b].z() - c.z();
          if (dz < -2) continue;
          if (dz > 2) break;
          const std::uint32_t gb = base_ + b;
          if (uf.find(gb) == uf.find(cell_of_p)) continue;
          for (std::uint32_t j = start_[b]; j < start_[b + 1]; ++j) {
            if ((sorted_[j] - p).squaredNorm() <= tol2_) {
              uf.unite(gb, cell_of_p);
              break;
            }
          }
        }
      }
    }
  }

  /// Cell coordinates of `p`; throws `InvalidArgument` when outside the ±2²⁰-cell key range.
  [[nodiscard]] Eigen::Vector3i coord(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f q = p * inv_cell_;
    for (int d = 0; d < 3; ++d) {
      if (!(std::abs(q[d]) < static_cast<float>(kMaxCellCoord))) {
        raise_invalid("point clustering: coordinate ", p[d],
                      " m is more than 2^20 cells (tolerance/sqrt(3)) ",
                      "from the origin; move the cloud nearer the origin or raise the tolerance");
      }
    }
    return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
            static_cast<int>(std::floor(q.z()))};
  }

 private:
  /// Joins the cells of columns ca and cb (cb after ca in the half-neighbourhood; `same` when
  /// they are one column, then only pairs with b above a) whose z differs by at most 2; in the
  /// `near` pass only offsets within one cell on every axis.
  void join_columns(std::size_t ca, std::size_t cb, bool same, bool near, bool near_column,
                    UnionFind& uf) const {
    std::uint32_t lo = column_start_[cb];
    const std::uint32_t end_b = column_start_[cb + 1];
    for (std::uint32_t ka = column_start_[ca]; ka < column_start_[ca + 1]; ++ka) {
      const std::uint32_t a = ka;
      const int za = coords_[a].z();
      while (lo < end_b && coords_[lo].z() < za - 2) ++lo;
      const std::uint32_t ga = base_ + a;
      for (std::uint32_t kb = lo; kb < end_b; ++kb) {
        const std::uint32_t b = kb;
        const int dz = coords_[b].z() - za;
        if (dz > 2) break;
        if (same && dz <= 0) continue;
        const bool near_offset = near_column && dz >= -1 && dz <= 1;
        if (near_offset != near) continue;
        const std::uint32_t gb = base_ + b;
        if (uf.find(ga) == uf.find(gb)) continue;
        if (any_pair(a, b)) uf.unite(ga, gb);
      }
    }
  }

  /// Squared distance between the boxes of cells a and b (0 when they overlap).
  [[nodiscard]] float box_gap2(std::size_t a, std::size_t b) const {
    const Eigen::Vector3f gap =
        (lo_[b] - hi_[a]).cwiseMax(lo_[a] - hi_[b]).cwiseMax(Eigen::Vector3f::Zero());
    return gap.squaredNorm();
  }
  /// True when some point of cell a is within the tolerance of some point of cell b. The cells'
  /// point boxes decide most pairs without touching a point: too far apart, or so close that
  /// every pair qualifies.
  [[nodiscard]] bool any_pair(std::size_t a, std::size_t b) const {
    if (box_gap2(a, b) > tol2_) return false;
    const Eigen::Vector3f span = hi_[a].cwiseMax(hi_[b]) - lo_[a].cwiseMin(lo_[b]);
    if (span.squaredNorm() <= tol2_) return true;
    if (start_[a + 1] - start_[a] > start_[b + 1] - start_[b]) std::swap(a, b);
    for (std::uint32_t i = start_[a]; i < start_[a + 1]; ++i) {
      const Eigen::Vector3f& p = sorted_[i];
      // Points of a farther than the tolerance from b's box cannot pair with any of b's points.
      if ((lo_[b] - p).cwiseMax(p - hi_[b]).cwiseMax(Eigen::Vector3f::Zero()).squaredNorm() > tol2_)
        continue;
      for (std::uint32_t j = start_[b]; j < start_[b + 1]; ++j) {
        if ((p - sorted_[j]).squaredNorm() <= tol2_) return true;
      }
    }
    return false;
  }
  float tol2_ = 0.0f;
  float inv_cell_ = 1.0f;
  std::uint32_t base_ = 0;
  CellTable table_;                          // cell key → cell id
  CellTable columns_;                        // (x, y) key → column id
  std::vector<std::uint32_t> column_start_;  // first cell of each column (cells: by column, z)
  std::vector<std::array<std::int32_t, 2>> column_xy_;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<Eigen::Vector3f> lo_, hi_;  // per cell: box of its points
  std::vector<std::uint32_t> start_;
  std::vector<Eigen::Vector3f> sorted_;
  std::vector<std::int32_t> cell_of_member_;
};

/// Gathers the finite, unmasked points of `cloud` (ascending original index) into `pts`/`index`
/// and counts the rest into `out`.
template <class C>
void gather_points(const C& cloud, std::span<const std::uint8_t> skip,
                   std::vector<Eigen::Vector3f>& pts, std::vector<std::uint32_t>& index,
                   PointClusters& out) {
  const GatherCounts counts = gather_finite_points(cloud, skip, pts, index);
  out.masked_points += counts.masked;
  out.invalid_points += counts.invalid;
}

/// Turns the components of the points' cells into clusters of original indices: ordered by
/// smallest index, sizes outside [min_points, max_points] dropped (counted in `out`). Points with
/// `cell[k] == kNoCell` are not clustered.
inline constexpr std::uint32_t kNoCell = ~std::uint32_t{0};
inline void emit_clusters(std::span<const std::uint32_t> cell, std::span<const std::uint32_t> index,
                          UnionFind& uf, std::size_t total_cells, std::size_t min_points,
                          std::size_t max_points, PointClusters& out) {
  std::vector<std::int32_t> cluster_of_root(total_cells, -1);
  std::vector<PointIndices> clusters;
  for (std::size_t k = 0; k < cell.size(); ++k) {
    if (cell[k] == kNoCell) continue;
    const std::uint32_t root = uf.find(cell[k]);
    std::int32_t& id = cluster_of_root[root];
    if (id < 0) id = static_cast<std::int32_t>(clusters.size()), clusters.emplace_back();
    clusters[static_cast<std::size_t>(id)].push_back(index[k]);
  }
  out.clusters.reserve(clusters.size());
  for (PointIndices& c : clusters) {
    if (c.size() < min_points || c.size() > max_points) {
      out.dropped_points += c.size();
      continue;
    }
    out.clusters.push_back(std::move(c));
  }
}

}  // namespace moth::detail
