#pragma once
/// \file
/// Small vocabulary types shared by every layer: class labels and track identifiers.

#include <cstdint>

namespace moth {

/// A semantic class. Values are application-defined (see `moth::ClassNames` in `io/` for the
/// mapping to names); `kUnknownClass` means "no label". Labels compare by value only.
using ClassId = std::int32_t;
/// The label of an unclassified detection or track.
inline constexpr ClassId kUnknownClass = -1;

/// Well-known class ids used by moth's simulator, tools and defaults. Applications may use any
/// other non-negative values.
namespace classes {
inline constexpr ClassId kPerson = 0;
inline constexpr ClassId kCar = 1;
inline constexpr ClassId kCyclist = 2;
inline constexpr ClassId kRobotArm = 3;
inline constexpr ClassId kBall = 4;
inline constexpr ClassId kDrone = 5;
inline constexpr ClassId kSmallObject = 6;
inline constexpr ClassId kStatic = 7;  ///< Background structure (walls, furniture).
}  // namespace classes

/// A track identifier. Trackers hand out increasing ids and never reuse one.
using TrackId = std::int64_t;
/// The id of "no track".
inline constexpr TrackId kNoTrack = -1;

}  // namespace moth
