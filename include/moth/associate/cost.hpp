#pragma once
/// \file
/// The `Cost` concept: the price of pairing one track with one detection, or "not at all".
///
/// A cost is a callable `c(track, detection) -> std::optional<double>`: lower is better,
/// `std::nullopt` means gated out (the pair is never made). `track` is a *track view* the tracker
/// passes, already predicted to the detection's time, with:
/// - `track.filter()`        the predicted `Filter` (position, covariance, gating functions);
/// - `track.record()`        the `moth::Track` record (label, hits, last box, ...);
/// - `track.measure(det)`    the detection as the filter's `(Measurement, MeasurementCovariance)`;
/// - `track.predicted_box()` the track's `Box3` at the prediction time, if it has one.
/// Costs are pure functions of their arguments (no state), so the tracker may evaluate them in
/// any order or in parallel. Combinators: `SumCost` (weighted sum, gated if any part is),
/// `GatedCost` (a cost that only counts when a second one passes its gate), `LabelGate`.

#include <array>
#include <concepts>
#include <optional>
#include <tuple>
#include <utility>

#include "moth/core/types.hpp"

namespace moth {

/// A pairing cost between a track view `View` and a detection `Det` (see the file comment).
template <class C, class View, class Det>
concept Cost = std::copy_constructible<C> && requires(const C& c, const View& v, const Det& d) {
  { c(v, d) } -> std::convertible_to<std::optional<double>>;
};

/// Costs that know their own gate: `c.max_cost(measurement_dim)` is the largest cost a pair can
/// have (the tracker's default threshold, in the cost's units).
template <class C>
concept BoundedCost = requires(const C& c, int measurement_dim) {
  { c.max_cost(measurement_dim) } -> std::convertible_to<double>;
};

/// The weighted sum of several costs; gated out when any of them is.
template <class... Costs>
class SumCost {
 public:
  /// Each cost with weight 1.
  explicit SumCost(Costs... costs) : costs_(std::move(costs)...) { weights_.fill(1.0); }
  /// Costs with explicit non-negative weights.
  SumCost(std::array<double, sizeof...(Costs)> weights, Costs... costs)
      : costs_(std::move(costs)...), weights_(weights) {}

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    return sum(v, d, std::index_sequence_for<Costs...>{});
  }

  /// The weighted sum of the parts' gates (e.g. a χ² gate with weight 1 plus a distance gate
  /// with weight 0 gives the χ² gate).
  [[nodiscard]] double max_cost(int measurement_dim) const
    requires(BoundedCost<Costs> && ...)
  {
    return bound(measurement_dim, std::index_sequence_for<Costs...>{});
  }

 private:
  template <class View, class Det, std::size_t... I>
  std::optional<double> sum(const View& v, const Det& d, std::index_sequence<I...>) const {
    double total = 0.0;
    bool gated = false;
    // Stops at the first gated part; later parts are not evaluated.
    (([&] {
       if (gated) return;
       const std::optional<double> c = std::get<I>(costs_)(v, d);
       if (!c) {
         gated = true;
       } else {
         total += weights_[I] * *c;
       }
     }()),
     ...);
    if (gated) return std::nullopt;
    return total;
  }

  template <std::size_t... I>
  double bound(int measurement_dim, std::index_sequence<I...>) const {
    return (0.0 + ... + (weights_[I] == 0.0 ? 0.0 : weights_[I] * std::get<I>(costs_).max_cost(measurement_dim)));
  }

  std::tuple<Costs...> costs_;
  std::array<double, sizeof...(Costs)> weights_{};
};

/// `cost` where `gate` passes (returns a value), gated out elsewhere: e.g. a HOG appearance
/// cost gated by mask IoU, or a distance cost gated by 3D IoU.
template <class Inner, class Gate>
class GatedCost {
 public:
  GatedCost(Inner cost, Gate gate) : cost_(std::move(cost)), gate_(std::move(gate)) {}

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    if (!gate_(v, d)) return std::nullopt;
    return cost_(v, d);
  }

  /// The inner cost's gate.
  [[nodiscard]] double max_cost(int measurement_dim) const
    requires BoundedCost<Inner>
  {
    return cost_.max_cost(measurement_dim);
  }

 private:
  Inner cost_;
  Gate gate_;
};

/// `cost` only between a track and a detection of compatible classes: equal labels, or (when
/// `unknown_matches_any`) either label `kUnknownClass`.
template <class Inner>
class LabelGate {
 public:
  explicit LabelGate(Inner cost, bool unknown_matches_any = false)
      : cost_(std::move(cost)), unknown_matches_any_(unknown_matches_any) {}

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    const ClassId a = v.record().label, b = d.label;
    const bool compatible =
        a == b || (unknown_matches_any_ && (a == kUnknownClass || b == kUnknownClass));
    if (!compatible) return std::nullopt;
    return cost_(v, d);
  }

  /// The inner cost's gate.
  [[nodiscard]] double max_cost(int measurement_dim) const
    requires BoundedCost<Inner>
  {
    return cost_.max_cost(measurement_dim);
  }

 private:
  Inner cost_;
  bool unknown_matches_any_;
};

}  // namespace moth
