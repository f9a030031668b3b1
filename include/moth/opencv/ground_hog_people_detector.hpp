#pragma once
/// \file
/// `GroundHogPeopleDetector`: the ground-based RGB-D people detector of Munaro & Menegatti
/// ("Fast RGB-D people tracking for service robots", Autonomous Robots 37(3), 2014), a
/// depth-aware `Detector2D` over `RgbdPeopleInput` (colour image + the depth camera's cloud +
/// the projection between them). Candidates come from the depth
/// (`GroundPeopleCandidates`, moth/sensor/ground_people_candidates.hpp: ground plane, clusters of
/// person height, head-based sub-clusters); each candidate's colour window is then scored by
/// OpenCV's HOG + linear SVM people model (Dalal & Triggs, CVPR 2005;
/// `cv::HOGDescriptor::getDefaultPeopleDetector`) on that one window only, at the scale the depth
/// gives, instead of a sliding window over an image pyramid. Windows cut by the image border are
/// padded by replicating the border, so people close to the camera whose feet are out of view
/// are still scored.
///
/// The window: the candidate's head-top and foot rows in the colour image give the person's
/// height h in pixels; the HOG window is 64 × 128 with the person 96 pixels tall in it (the
/// INRIA training crops'), so the scored window is 4h/3 tall, 2h/3 wide, centred on the head's
/// column, h/6 above the head, and scored at 3 × 3 offsets of one HOG cell (8 window pixels),
/// the best margin counting. Boxes reported are the person's (head to foot, h/2 wide), in
/// colour pixels, labelled `classes::kPerson`, scored by the SVM margin. A candidate whose foot
/// is below the image (cut off by the bottom edge) passes at a lower margin
/// (`GroundHogPeopleParams::cut_margin`).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <functional>
#include <optional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/box.hpp"
#include "moth/core/error.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/core/simd.hpp"
#include "moth/core/types.hpp"
#include "moth/opencv/image_view.hpp"
#include "moth/sensor/detector_2d.hpp"
#include "moth/sensor/ground_people_candidates.hpp"

namespace moth {

namespace detail {

/// One tap of an area-averaging resize along one axis: destination index `d` takes source index
/// `s` with weight `w`.
struct AreaTap {
  int d = 0, s = 0;
  float w = 0.0f;
};

/// The taps of OpenCV's `INTER_AREA` decimation from `ssize` to `dsize` samples (dsize ≤ ssize),
/// computed as OpenCV 4 does (`computeResizeAreaTab`, in double, weights rounded to float), so
/// that the same source samples carry the same weights: each destination sample is the mean of
/// the source interval [d·scale, (d + 1)·scale), partial samples at its ends weighted by the
/// covered fraction.
inline void area_taps(int ssize, int dsize, std::vector<AreaTap>& taps) {
  taps.clear();
  const double scale = 1.0 / (static_cast<double>(dsize) / ssize);
  for (int d = 0; d < dsize; ++d) {
    const double f1 = d * scale, f2 = f1 + scale;
    const double cell = std::min(scale, ssize - f1);
    int s2 = static_cast<int>(std::floor(f2));
    s2 = std::min(s2, ssize - 1);
    const int s1 = std::min(static_cast<int>(std::ceil(f1)), s2);
    if (s1 - f1 > 1e-3) taps.push_back({d, s1 - 1, static_cast<float>((s1 - f1) / cell)});
    for (int s = s1; s < s2; ++s) taps.push_back({d, s, static_cast<float>(1.0 / cell)});
    if (f2 - s2 > 1e-3) {
      taps.push_back({d, s2, static_cast<float>(std::min(std::min(f2 - s2, 1.0), cell) / cell)});
    }
  }
}

/// Area-averaging downscale of the region `r` of the 8-bit BGR image `img` (the region may
/// extend past the image: outside pixels repeat the nearest border pixel, as
/// `cv::copyMakeBorder(..., cv::BORDER_REPLICATE)` would) to `out` (`dst` pixels, CV_8UC3).
/// The same taps as `cv::resize(..., cv::INTER_AREA)` of the padded region, so the result
/// equals it up to float rounding (±1 grey level at most, rarely); only for downscales
/// (`r` at least `dst` on both axes). Rows are reduced first (whole rows at a time, a loop the
/// compiler vectorises), then columns on the few remaining rows: OpenCV's columns-first order
/// does the scalar column work on every source row.
class AreaDownscaler {
 public:
  void resize(const cv::Mat& img, const cv::Rect& r, cv::Size dst, cv::Mat& out) {
    MOTH_ASSERT(!img.empty() && img.type() == CV_8UC3 && r.width >= dst.width &&
                    r.height >= dst.height,
                "AreaDownscaler: non-empty BGR image, downscale only");
    area_taps(r.width, dst.width, xtaps_);
    area_taps(r.height, dst.height, ytaps_);
    // The image columns the region reads: [xa, xb); outside columns repeat the edge ones.
    const int xa = std::clamp(r.x, 0, img.cols - 1);
    const int xb = std::clamp(r.x + r.width, xa + 1, img.cols);
    const auto n = static_cast<std::size_t>(3 * (xb - xa));
    rows_.assign(n + 1, 0.0f);  // one slack float: the SSE2 column pass reads four at a time
    // Source indices into the image (clamped: the replicated border), and taps of one
    // destination sample that read the same clamped source merged into one (their weights
    // summed): a region hanging past the image edge then costs no more than its inside.
    const auto clamp_merge = [](std::vector<AreaTap>& taps, int offset, int lo, int hi) {
      std::size_t o = 0;
      for (std::size_t t = 0; t < taps.size(); ++t) {
        AreaTap a = taps[t];
        a.s = std::clamp(offset + a.s, lo, hi);
        if (o > 0 && taps[o - 1].d == a.d && taps[o - 1].s == a.s) {
          taps[o - 1].w += a.w;
        } else {
          taps[o++] = a;
        }
      }
      taps.resize(o);
    };
    clamp_merge(xtaps_, r.x, xa, xb - 1);
    clamp_merge(ytaps_, r.y, 0, img.rows - 1);
    for (AreaTap& t : xtaps_) t.s = 3 * (t.s - xa);  // float offset in the row buffer
    out.create(dst, CV_8UC3);
    std::size_t k = 0;
    for (int dy = 0; dy < dst.height; ++dy) {
      float* acc = rows_.data();
      if (k == ytaps_.size() || ytaps_[k].d != dy) {
        std::fill(rows_.begin(), rows_.begin() + static_cast<std::ptrdiff_t>(n), 0.0f);
      }
      bool first = true;  // the first pass writes the row buffer instead of adding to it
      // Two source rows per pass (a second of weight 0 when the count is odd).
      const auto row = [&](std::size_t t) {
        return img.ptr<std::uint8_t>(ytaps_[t].s) + 3 * xa;
      };
      while (k < ytaps_.size() && ytaps_[k].d == dy) {
        const bool pair = k + 1 < ytaps_.size() && ytaps_[k + 1].d == dy;
        const std::uint8_t* a = row(k);
        const std::uint8_t* b = pair ? row(k + 1) : a;
        const float wa = ytaps_[k].w, wb = pair ? ytaps_[k + 1].w : 0.0f;
        k += pair ? 2 : 1;
#ifdef MOTH_SIMD_AVX2
        if (avx2_) {
          first ? add_rows_avx2<true>(acc, a, wa, b, wb, n)
                : add_rows_avx2<false>(acc, a, wa, b, wb, n);
          first = false;
          continue;
        }
#endif
        first ? add_rows<true>(acc, a, wa, b, wb, n) : add_rows<false>(acc, a, wa, b, wb, n);
        first = false;
      }
      // Each destination pixel's taps are consecutive: sums in registers, not through memory.
      std::uint8_t* d = out.ptr<std::uint8_t>(dy);
      std::size_t j = 0;
      for (int x = 0; x < dst.width; ++x) {
        float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f;
#ifdef MOTH_SIMD_SSE2
        // The three channels in lanes 0–2 (lane 3 reads the next pixel or the slack float and
        // is dropped): the same products and sums as the scalar loop.
        __m128 sum = _mm_setzero_ps();
        for (; j < xtaps_.size() && xtaps_[j].d == x; ++j) {
          sum = _mm_add_ps(sum, _mm_mul_ps(_mm_set1_ps(xtaps_[j].w), _mm_loadu_ps(acc + xtaps_[j].s)));
        }
        alignas(16) float lanes[4];
        _mm_store_ps(lanes, sum);
        s0 = lanes[0], s1 = lanes[1], s2 = lanes[2];
#else
        for (; j < xtaps_.size() && xtaps_[j].d == x; ++j) {
          const float* a = acc + xtaps_[j].s;
          const float w = xtaps_[j].w;
          s0 += w * a[0], s1 += w * a[1], s2 += w * a[2];
        }
#endif
        d[3 * x] = cv::saturate_cast<std::uint8_t>(s0);
        d[3 * x + 1] = cv::saturate_cast<std::uint8_t>(s1);
        d[3 * x + 2] = cv::saturate_cast<std::uint8_t>(s2);
      }
    }
  }

 private:
  // acc[i] += wa · a[i] + wb · b[i] (kFirst: acc[i] = …, the same floats as adding to 0 for
  // these non-negative sums): the row pass, plain loops: the AVX2 copy runs them eight lanes
  // wide, without FMA contraction, so both give the same floats.
  template <bool kFirst>
  MOTH_ALWAYS_INLINE static void add_rows(float* acc, const std::uint8_t* a, float wa,
                                          const std::uint8_t* b, float wb, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      const float v = wa * static_cast<float>(a[i]) + wb * static_cast<float>(b[i]);
      acc[i] = kFirst ? v : acc[i] + v;
    }
  }
#ifdef MOTH_SIMD_AVX2
  template <bool kFirst>
  MOTH_TARGET_AVX2 static void add_rows_avx2(float* acc, const std::uint8_t* a, float wa,
                                             const std::uint8_t* b, float wb, std::size_t n) {
    add_rows<kFirst>(acc, a, wa, b, wb, n);
  }
  bool avx2_ = simd_isa_available(SimdIsa::kAvx2);
#endif
  std::vector<AreaTap> xtaps_, ytaps_;
  std::vector<float> rows_;
};

}  // namespace detail

/// One RGB-D frame for `GroundHogPeopleDetector`; non-owning (everything must outlive `detect`).
struct RgbdPeopleInput {
  const cv::Mat* colour = nullptr;  ///< 8-bit BGR or grey colour image.
  const Cloud3f* cloud = nullptr;   ///< Depth camera cloud, its optical frame, metres (NaN ok).
  /// Depth-camera point → colour pixel (x right, y down), or nullopt (behind the camera).
  std::function<std::optional<Eigen::Vector2d>(const Eigen::Vector3f&)> to_colour;
};

/// Parameters of `GroundHogPeopleDetector`.
struct GroundHogPeopleParams {
  GroundPeopleParams candidates;  ///< The depth stage.
  /// SVM margin a window needs, finite. 0 is the SVM's own decision boundary (OpenCV's
  /// `detectMultiScale` default hit threshold).
  double min_score = 0.0;
  /// How much lower the margin of a candidate cut off by the image's bottom edge (its foot
  /// below the image: a person near the camera) may be, ≥ 0, finite: `min_score − cut_margin`.
  /// Its window's lower part is the replicated border row, not legs, which takes margin from a
  /// real person; the candidate is still a person-height object standing on the floor near the
  /// camera (the depth stage). 1: on rgbd-lab (camera 2.35 m up, 27° down) such candidates
  /// were all people, their margins' median −0.9, while −2 still rejects three quarters of the
  /// non-person candidates of the recording. 0: the same check for every candidate.
  double cut_margin = 1.0;

  void validate() const {
    candidates.validate();
    if (!std::isfinite(min_score)) raise_invalid("GroundHogPeopleParams.min_score must be finite");
    if (!(cut_margin >= 0.0 && std::isfinite(cut_margin))) {
      raise_invalid("GroundHogPeopleParams.cut_margin = ", cut_margin, " must be finite and >= 0");
    }
  }
};

/// The detector (see the file comment). Holds the HOG model and scratch: one per thread.
class GroundHogPeopleDetector {
 public:
  explicit GroundHogPeopleDetector(GroundHogPeopleParams params = {})
      : p_((params.validate(), params)), candidates_(p_.candidates) {
    svm_ = cv::HOGDescriptor::getDefaultPeopleDetector();
    svmd_.assign(svm_.begin(), svm_.end());
  }

  [[nodiscard]] const GroundHogPeopleParams& params() const noexcept { return p_; }

  /// People in `in` (see the file comment). Throws `InvalidArgument` for a missing colour image
  /// or cloud, an image that is not 8-bit grey or BGR, or a missing projection.
  [[nodiscard]] std::vector<Detection2D> detect(const RgbdPeopleInput& in,
                                                std::int64_t /*frame*/ = 0) {
    if (in.colour == nullptr || in.colour->empty()) {
      raise_invalid("GroundHogPeopleDetector::detect: no colour image");
    }
    if (in.cloud == nullptr) raise_invalid("GroundHogPeopleDetector::detect: no cloud");
    if (!in.to_colour) raise_invalid("GroundHogPeopleDetector::detect: no projection");
    const cv::Mat& img = *in.colour;
    if (img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3)) {
      raise_invalid("GroundHogPeopleDetector::detect: image type ", cv_type_name(img.type()),
                    "; expected CV_8UC1 or CV_8UC3 (BGR)");
    }
    last_ = candidates_.detect(*in.cloud);
    // Every candidate's region becomes one tile (the 3 × 3 windows shifted by a cell, plus a
    // rim), and OpenCV's HOG runs on the tile's 3 × 3 windows at a one-cell stride: that is the
    // call whose blocks OpenCV computes once and shares between the windows (with explicit
    // locations it computes every window's 105 blocks afresh). It runs on the view of the
    // tile without its rim: OpenCV's gradients at a view's edge read the pixels around the view
    // (`locateROI`), so the rim serves only those one-pixel neighbours, and the descriptors are
    // those of the windows alone.
    const std::size_t n = last_.candidates.size();
    boxes_.assign(n, std::nullopt);
    scores_.assign(n, -std::numeric_limits<double>::infinity());
    tile_.create(kTileH, kTileW, img.type());
    std::vector<Detection2D> out;
    const std::size_t len = svm_.size() - 1;  // weights, then the bias
    constexpr int kGrid = 3;  // windows per tile row and column
    const cv::Rect windows(kPad, kPad, 64 + 2 * kShift, 128 + 2 * kShift);
    for (std::size_t k = 0; k < n; ++k) {
      boxes_[k] = GroundPeopleCandidates::image_box(last_.candidates[k], in.to_colour);
      if (!boxes_[k]) continue;
      if (make_tile(img, *boxes_[k], tile_)) {
        descriptor_.clear();
        hog_.compute(tile_(windows), descriptor_, cv::Size(kShift, kShift), cv::Size(0, 0));
        MOTH_ASSERT(descriptor_.size() == static_cast<std::size_t>(kGrid * kGrid) * len,
                    "GroundHogPeopleDetector: unexpected HOG window count");
        for (int wy = 0; wy < kGrid; ++wy) {
          for (int wx = 0; wx < kGrid; ++wx) {
            const float* d =
                descriptor_.data() + static_cast<std::size_t>(wy * kGrid + wx) * len;
            scores_[k] = std::max(scores_[k], margin(d, len));
          }
        }
      }
      const bool cut = boxes_[k]->max.y() >= static_cast<double>(img.rows);
      const double threshold = cut ? p_.min_score - p_.cut_margin : p_.min_score;
      if (scores_[k] >= threshold) out.push_back({*boxes_[k], classes::kPerson, scores_[k]});
    }
    return out;
  }

  /// The depth stage's result of the last `detect` (candidates, ground).
  [[nodiscard]] const GroundPeopleResult& last_candidates() const noexcept { return last_; }
  /// The SVM margin of each of the last candidates (−∞: no window).
  [[nodiscard]] const std::vector<double>& last_scores() const noexcept { return scores_; }

 private:
  // The SVM margin of one window's descriptor `d` (`len` values): the bias plus the dot
  // product, in double, over four interleaved partial sums (independent chains the processor
  // overlaps; one chain waits on every add).
  [[nodiscard]] double margin(const float* d, std::size_t len) const {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    std::size_t i = 0;
    for (; i + 4 <= len; i += 4) {
      s0 += svmd_[i] * d[i], s1 += svmd_[i + 1] * d[i + 1];
      s2 += svmd_[i + 2] * d[i + 2], s3 += svmd_[i + 3] * d[i + 3];
    }
    for (; i < len; ++i) s0 += svmd_[i] * d[i];
    return svmd_[len] + ((s0 + s1) + (s2 + s3));
  }

  // The candidate's region (the HOG window plus kShift window pixels each side), scaled to
  // window pixels, into the centre of `tile`, its rim (kPad) replicated from the region's edge;
  // false when the region misses the image.
  bool make_tile(const cv::Mat& img, const Box2& person, cv::Mat& tile) {
    const double h = person.max.y() - person.min.y();
    const double cx = 0.5 * (person.min.x() + person.max.x());
    const double wh = h * 4.0 / 3.0, ww = wh / 2.0, scale = 128.0 / wh;
    const double m = kShift / scale;
    const int x0 = static_cast<int>(std::lround(cx - 0.5 * ww - m));
    const int y0 = static_cast<int>(std::lround(person.min.y() - h / 6.0 - m));
    const int w = std::max(8, static_cast<int>(std::lround(ww + 2.0 * m)));
    const int hh = std::max(16, static_cast<int>(std::lround(wh + 2.0 * m)));
    if (x0 >= img.cols || y0 >= img.rows || x0 + w <= 0 || y0 + hh <= 0) return false;
    const cv::Size wsize(64 + 2 * kShift, 128 + 2 * kShift);
    if (img.type() == CV_8UC3 && w >= wsize.width && hh >= wsize.height) {
      area_.resize(img, cv::Rect(x0, y0, w, hh), wsize, window_);
      cv::copyMakeBorder(window_, tile, kPad, kPad, kPad, kPad, cv::BORDER_REPLICATE);
      return true;
    }
    // Out-of-image parts replicated from the border (people whose feet are out of view).
    const cv::Rect inside = cv::Rect(x0, y0, w, hh) & cv::Rect(0, 0, img.cols, img.rows);
    const cv::Mat* region = &crop_;
    if (inside.width == w && inside.height == hh) {
      crop_ = img(inside);
    } else {
      cv::copyMakeBorder(img(inside), crop_, inside.y - y0, (y0 + hh) - (inside.y + inside.height),
                         inside.x - x0, (x0 + w) - (inside.x + inside.width), cv::BORDER_REPLICATE);
    }
    cv::resize(*region, window_, cv::Size(64 + 2 * kShift, 128 + 2 * kShift), 0, 0,
               cv::INTER_AREA);
    cv::copyMakeBorder(window_, tile, kPad, kPad, kPad, kPad, cv::BORDER_REPLICATE);
    return true;
  }

  static constexpr int kShift = 8;  // window pixels: one HOG cell
  static constexpr int kPad = 8;    // tile rim, so no window's gradients see the next tile
  static constexpr int kTileW = 64 + 2 * kShift + 2 * kPad, kTileH = 128 + 2 * kShift + 2 * kPad;

  GroundHogPeopleParams p_;
  GroundPeopleCandidates candidates_;
  GroundPeopleResult last_;
  cv::HOGDescriptor hog_;  // 64 × 128, OpenCV's default people layout (3780 values)
  std::vector<float> svm_, descriptor_;
  std::vector<double> svmd_, scores_;  // svmd_: the SVM in double
  std::vector<std::optional<Box2>> boxes_;
  cv::Mat crop_, window_, tile_;
  detail::AreaDownscaler area_;
};

static_assert(Detector2D<GroundHogPeopleDetector, RgbdPeopleInput>);

}  // namespace moth
