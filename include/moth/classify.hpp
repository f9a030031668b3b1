#pragma once
/// \file
/// Facade for classifiers: the size/ratio cluster classifier (Azim & Aycard).
#include "moth/classify/size_ratio_classifier.hpp"
