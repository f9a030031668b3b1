#pragma once
/// \file
/// `LabelVote`: the class of a track as the majority of its last K observed labels (the HMD
/// study: "the last 25 classes assigned to the object are stored and the assigned class is the
/// most often detected one").

#include <algorithm>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/types.hpp"

namespace moth {

/// Majority label over a sliding window of the last `window` observations. Ties go to the tied
/// label observed most recently. `kUnknownClass` observations count like any other label when
/// added; use `add` only for labelled observations if unknowns should not vote.
class LabelVote {
 public:
  explicit LabelVote(int window = 25) : window_(window) {
    if (window < 1) raise_invalid("LabelVote: window = ", window, " must be >= 1");
    ring_.reserve(static_cast<std::size_t>(window));
  }

  /// Records one observed label, forgetting the oldest beyond the window.
  void add(ClassId label) {
    if (static_cast<int>(ring_.size()) < window_) {
      ring_.push_back(label);
    } else {
      ring_[next_] = label;
    }
    next_ = (next_ + 1) % static_cast<std::size_t>(window_);
  }

  /// The majority label, or `kUnknownClass` before the first observation.
  [[nodiscard]] ClassId majority() const {
    ClassId best = kUnknownClass;
    int best_count = 0;
    // Walk from newest to oldest so that, on equal counts, the most recent label wins.
    const std::size_t n = ring_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t idx = (next_ + n - 1 - k) % n;
      const ClassId label = ring_[idx];
      const int count = static_cast<int>(std::count(ring_.begin(), ring_.end(), label));
      if (count > best_count) {
        best = label;
        best_count = count;
      }
    }
    return best;
  }

  /// Number of observations currently in the window.
  [[nodiscard]] int size() const noexcept { return static_cast<int>(ring_.size()); }
  [[nodiscard]] int window() const noexcept { return window_; }

 private:
  int window_;
  std::vector<ClassId> ring_;
  std::size_t next_ = 0;
};

}  // namespace moth
