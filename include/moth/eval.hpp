#pragma once
/// \file
/// Facade for evaluation metrics (part of moth::tools): CLEAR MOT, identity (IDF1), HOTA,
/// position-error statistics and the similarity builders they use.
#include "moth/eval/clear.hpp"
#include "moth/eval/hota.hpp"
#include "moth/eval/identity.hpp"
#include "moth/eval/matching.hpp"
#include "moth/eval/position_error.hpp"
#include "moth/eval/sequence.hpp"
#include "moth/eval/similarity.hpp"
