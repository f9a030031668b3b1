#pragma once
/// \file
/// Facade of moth's motion filters: the `Filter`, `MotionModel` and `LinearMotionModel`
/// concepts, `KalmanFilter`, `UnscentedKalmanFilter`, and the ready-made models.

#include "moth/filter/box_constant_velocity.hpp"
#include "moth/filter/constant_acceleration.hpp"
#include "moth/filter/constant_velocity.hpp"
#include "moth/filter/coordinated_turn.hpp"
#include "moth/filter/filter.hpp"
#include "moth/filter/kalman_filter.hpp"
#include "moth/filter/kinematics.hpp"
#include "moth/filter/linear_motion_model.hpp"
#include "moth/filter/model_hooks.hpp"
#include "moth/filter/motion_model.hpp"
#include "moth/filter/unscented_kalman_filter.hpp"
