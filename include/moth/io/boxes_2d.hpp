#pragma once
/// \file
/// 2D box files: the detections of any external detector, one box per line, for
/// `moth::RecordedDetector` (moth/sensor/recorded_detector.hpp). Part of `moth::tools`.
///
/// Format (ASCII, '\n' or "\r\n" line ends), one box per line, fields separated by spaces or
/// tabs:
///
///     frame label score x1 y1 x2 y2
///
/// - `frame`: the frame number, an integer ≥ 0;
/// - `label`: a class id (an integer ≥ −1, −1 = unknown, `moth::classes` for moth's own) or a
///   class name moth knows (`Person`, `Car`, ..., `moth::io::class_from_name`);
/// - `score`: the detector's confidence, a finite number;
/// - `x1 y1 x2 y2`: the box corners in pixels (x right, y down, integer coordinates at pixel
///   centres), finite, with x1 ≤ x2 and y1 ≤ y2.
/// Blank lines and lines whose first non-blank character is `#` are ignored. Frames may come
/// in any order.

#include <filesystem>
#include <string_view>
#include <vector>

#include "moth/sensor/detector_2d.hpp"

namespace moth::io {

/// Parses `text` in the format above. Throws `InvalidArgument` "<source>:<line>: <reason>" for a
/// line without exactly seven fields, a non-numeric or out-of-range value, an unknown class
/// name or inverted corners.
[[nodiscard]] std::vector<FrameDetection2D> parse_boxes_2d(std::string_view text,
                                                           std::string_view source = "<text>");

/// Reads a 2D box file (see `parse_boxes_2d`); throws `InvalidArgument` naming the file when
/// it cannot be read.
[[nodiscard]] std::vector<FrameDetection2D> read_boxes_2d(const std::filesystem::path& path);

/// Writes `boxes` in the format above, labels as integers, numbers with round-trip precision.
/// Throws `InvalidArgument` naming the file when it cannot be written.
void write_boxes_2d(const std::filesystem::path& path, const std::vector<FrameDetection2D>& boxes);

}  // namespace moth::io
