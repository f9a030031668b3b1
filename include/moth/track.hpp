#pragma once
/// \file
/// Facade for track management: the tracker, lifecycle policies, measurers and label votes.
#include "moth/track/label_vote.hpp"
#include "moth/track/lifecycle.hpp"
#include "moth/track/measurer.hpp"
#include "moth/track/tracker.hpp"
