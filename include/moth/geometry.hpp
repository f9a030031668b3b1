#pragma once
/// \file
/// Facade for moth's geometry: rigid transforms, 2D and yawed 3D boxes with exact IoU.
#include "moth/geometry/box2.hpp"
#include "moth/geometry/box3.hpp"
#include "moth/geometry/transform.hpp"
