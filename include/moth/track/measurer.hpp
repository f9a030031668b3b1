#pragma once
/// \file
/// The `Measurer` concept: how a detection becomes a filter measurement, and how a track's box
/// follows its state. `PositionMeasurer` measures the detection's position (constant-velocity
/// and constant-acceleration filters); `BoxMeasurer` measures its whole yawed box (AB3DMOT's
/// 10-state `BoxConstantVelocity`).

#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <optional>
#include <utility>

#include "moth/core/error.hpp"
#include "moth/core/track.hpp"
#include "moth/geometry/box3.hpp"

namespace moth {

/// A measurer for filter `F` and detection type `Det`:
/// - `m.template measure<F>(det)` → `std::pair<F::Measurement, F::MeasurementCovariance>`
///   (throws `InvalidArgument` when the detection lacks what the measurement needs);
/// - `m.box(filter, record)` → the track's `Box3` for the filter's current state, if any.
template <class Ms, class F, class Det>
concept Measurer = std::copy_constructible<Ms> &&
    requires(const Ms& m, const F& f, const Det& d, const Track<F::kStateDim>& t) {
      { m.template measure<F>(d) } ->
          std::convertible_to<std::pair<typename F::Measurement, typename F::MeasurementCovariance>>;
      { m.box(f, t) } -> std::convertible_to<std::optional<Box3>>;
    };

/// Measures the first `F::kMeasurementDim` coordinates of the detection's position with the
/// matching block of its covariance (a 2D ground-plane filter takes x, y of a 3D detection).
/// The track's box is the last associated detection's box, moved to the filter's position.
struct PositionMeasurer {
  template <class F, class Det>
  [[nodiscard]] std::pair<typename F::Measurement, typename F::MeasurementCovariance> measure(
      const Det& d) const {
    constexpr int kM = F::kMeasurementDim;
    static_assert(kM <= Det::kDim,
                  "PositionMeasurer: the filter measures more coordinates than the detection has");
    return {d.position.template head<kM>(), d.covariance.template topLeftCorner<kM, kM>()};
  }

  template <class F, int N>
  [[nodiscard]] std::optional<Box3> box(const F& f, const Track<N>& t) const {
    if (!t.box) return std::nullopt;
    Box3 b = *t.box;
    constexpr int kP = std::min(F::kPositionDim, 3);
    b.centre.head<kP>() = f.position().template head<kP>();
    return b;
  }
};

/// Measures the detection's whole box as `[x, y, z, yaw, l, w, h]` (the order of
/// `BoxConstantVelocity`'s measurement): position variance from the detection's covariance
/// (x, y, and z when 3D), yaw and size variances from the parameters. Detections without a box
/// are refused with `InvalidArgument`.
struct BoxMeasurer {
  struct Params {
    double yaw_variance = 0.05;   ///< rad², > 0
    double size_variance = 0.05;  ///< m², > 0
    void validate() const {
      require_positive("BoxMeasurer: yaw_variance", yaw_variance);
      require_positive("BoxMeasurer: size_variance", size_variance);
    }
  };
  Params params{};

  template <class F, class Det>
  [[nodiscard]] std::pair<typename F::Measurement, typename F::MeasurementCovariance> measure(
      const Det& d) const {
    static_assert(F::kMeasurementDim == 7, "BoxMeasurer: the filter must measure [x y z yaw l w h]");
    if (!d.box) raise_invalid("BoxMeasurer: the detection has no box");
    typename F::Measurement z;
    z << d.box->centre, d.box->yaw, d.box->size;
    typename F::MeasurementCovariance R = F::MeasurementCovariance::Zero();
    constexpr int kP = std::min(Det::kDim, 3);
    R.template topLeftCorner<kP, kP>() = d.covariance.template topLeftCorner<kP, kP>();
    if constexpr (kP < 3) R(2, 2) = d.covariance(0, 0);
    R(3, 3) = params.yaw_variance;
    for (int i = 4; i < 7; ++i) R(i, i) = params.size_variance;
    return {z, R};
  }

  template <class F, int N>
  [[nodiscard]] std::optional<Box3> box(const F& f, const Track<N>&) const {
    const auto& x = f.state();
    return Box3{x.template head<3>(), x.template segment<3>(4), x(3)};
  }
};

}  // namespace moth
