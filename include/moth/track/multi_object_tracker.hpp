#pragma once
/// \file
/// The `MultiObjectTracker` concept: the back half every moth pipeline shares, one frame's
/// detections and their time in, the tracks reported this frame out. `Tracker<...>`
/// (moth/track/tracker.hpp) is the model moth ships; a pipeline's frame result carries the
/// tracker's own track and detection types.

#include <concepts>
#include <span>

#include "moth/core/timestamp.hpp"

namespace moth {

/// A multi-object tracker. Required:
/// - member types `DetectionType` (what a front end hands over, e.g. `Detection2`) and
///   `TrackType` (what it reports, e.g. `Track<4>`);
/// - `t.step(detections, time)` with `std::span<const DetectionType>` and a `Timestamp`: the
///   tracks reported this frame, as a contiguous range of `TrackType` (valid until the next
///   `step`); throws `InvalidArgument` for a time earlier than the previous frame's.
template <class T>
concept MultiObjectTracker = requires {
  typename T::DetectionType;
  typename T::TrackType;
}
&&requires(T& t, std::span<const typename T::DetectionType> detections, Timestamp time) {
  { t.step(detections, time) } -> std::convertible_to<std::span<const typename T::TrackType>>;
};

}  // namespace moth
