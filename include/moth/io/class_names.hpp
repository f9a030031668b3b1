#pragma once
/// \file
/// Names of moth's well-known classes (`moth::classes`), for file formats and tool output.
/// Part of `moth::tools`.

#include <optional>
#include <string_view>

#include "moth/core/types.hpp"

namespace moth::io {

/// The canonical name of a well-known class ("Person", "Car", ...), or "Unknown".
[[nodiscard]] std::string_view class_name(ClassId id) noexcept;

/// The class whose canonical name (or KITTI alias: "Pedestrian" for Person) is `name`,
/// compared case-sensitively; nullopt for names moth does not know.
[[nodiscard]] std::optional<ClassId> class_from_name(std::string_view name) noexcept;

}  // namespace moth::io
