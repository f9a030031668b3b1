#include "moth/io/class_names.hpp"

#include <array>
#include <utility>

namespace moth::io {
namespace {

constexpr std::array<std::pair<ClassId, std::string_view>, 8> kNames{{
    {classes::kPerson, "Person"},
    {classes::kCar, "Car"},
    {classes::kCyclist, "Cyclist"},
    {classes::kRobotArm, "RobotArm"},
    {classes::kBall, "Ball"},
    {classes::kDrone, "Drone"},
    {classes::kSmallObject, "SmallObject"},
    {classes::kStatic, "Static"},
}};

}  // namespace

std::string_view class_name(ClassId id) noexcept {
  for (const auto& [cid, name] : kNames) {
    if (cid == id) return name;
  }
  return "Unknown";
}

std::optional<ClassId> class_from_name(std::string_view name) noexcept {
  if (name == "Pedestrian") return classes::kPerson;
  for (const auto& [cid, n] : kNames) {
    if (n == name) return cid;
  }
  return std::nullopt;
}

}  // namespace moth::io
