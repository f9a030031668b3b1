#pragma once
/// \file
/// Facade for the PCL adapter (link moth::pcl).
#include "moth/pcl/point_cloud.hpp"
