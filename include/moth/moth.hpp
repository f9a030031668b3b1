#pragma once
/// \file
/// Everything in moth's core that builds with Eigen alone. Adapters (`moth/pcl/...`,
/// `moth/opencv/...`, `moth/octomap/...`) and `moth::tools` headers (`moth/eval/...`,
/// `moth/io/...`) are included separately.
#include "moth/core.hpp"
#include "moth/geometry.hpp"
