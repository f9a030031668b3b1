// Validation and id indexing of evaluation sequences.
#include "moth/eval/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "id_index.hpp"
#include "moth/core/error.hpp"

namespace moth {

namespace {

void require_unique(const std::vector<std::int64_t>& ids, std::size_t frame, const char* field) {
  std::unordered_set<std::int64_t> seen;
  seen.reserve(ids.size());
  for (const std::int64_t id : ids) {
    if (!seen.insert(id).second) {
      raise_invalid("EvalSequence: frame ", frame, ": ", field, " contains id ", id,
                    " twice; ids must be unique within a frame");
    }
  }
}

}  // namespace

void validate(const EvalSequence& sequence) {
  for (std::size_t f = 0; f < sequence.frames.size(); ++f) {
    const EvalFrame& frame = sequence.frames[f];
    require_unique(frame.gt_ids, f, "gt_ids");
    require_unique(frame.tracker_ids, f, "tracker_ids");
    const auto g = static_cast<Eigen::Index>(frame.gt_ids.size());
    const auto t = static_cast<Eigen::Index>(frame.tracker_ids.size());
    const Eigen::MatrixXd& s = frame.similarity;
    const bool empty_ok = (g == 0 || t == 0) && s.size() == 0;
    if (!empty_ok && (s.rows() != g || s.cols() != t)) {
      raise_invalid("EvalSequence: frame ", f, ": similarity is ", s.rows(), " x ", s.cols(),
                    "; expected ", g, " x ", t, " (gt_ids x tracker_ids)");
    }
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
      for (Eigen::Index j = 0; j < s.cols(); ++j) {
        const double v = s(i, j);
        if (!(v >= 0.0 && v <= 1.0)) {
          raise_invalid("EvalSequence: frame ", f, ": similarity(", i, ", ", j, ") = ", v,
                        " is out of range; allowed [0, 1]");
        }
      }
    }
  }
}

std::int64_t num_gt_detections(const EvalSequence& sequence) {
  std::int64_t n = 0;
  for (const EvalFrame& f : sequence.frames) n += static_cast<std::int64_t>(f.gt_ids.size());
  return n;
}

std::int64_t num_tracker_detections(const EvalSequence& sequence) {
  std::int64_t n = 0;
  for (const EvalFrame& f : sequence.frames) n += static_cast<std::int64_t>(f.tracker_ids.size());
  return n;
}

namespace detail {

namespace {

// Sorted unique ids (TrackEval: np.unique) and each frame's ids mapped to their rank.
void relabel(const EvalSequence& sequence, bool gt, std::vector<std::vector<int>>& out,
             int& num_ids, std::vector<double>& count) {
  std::vector<std::int64_t> all;
  for (const EvalFrame& f : sequence.frames) {
    const auto& ids = gt ? f.gt_ids : f.tracker_ids;
    all.insert(all.end(), ids.begin(), ids.end());
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  num_ids = static_cast<int>(all.size());
  count.assign(all.size(), 0.0);
  out.resize(sequence.frames.size());
  for (std::size_t f = 0; f < sequence.frames.size(); ++f) {
    const auto& ids = gt ? sequence.frames[f].gt_ids : sequence.frames[f].tracker_ids;
    out[f].resize(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const auto it = std::lower_bound(all.begin(), all.end(), ids[k]);
      const int index = static_cast<int>(it - all.begin());
      out[f][k] = index;
      count[static_cast<std::size_t>(index)] += 1.0;
    }
  }
}

}  // namespace

IdIndex index_ids(const EvalSequence& sequence) {
  IdIndex index;
  relabel(sequence, true, index.gt, index.num_gt_ids, index.gt_count);
  relabel(sequence, false, index.tracker, index.num_tracker_ids, index.tracker_count);
  index.num_gt_dets = num_gt_detections(sequence);
  index.num_tracker_dets = num_tracker_detections(sequence);
  return index;
}

const Eigen::MatrixXd& frame_similarity(const EvalFrame& frame, Eigen::MatrixXd& storage) {
  const auto g = static_cast<Eigen::Index>(frame.gt_ids.size());
  const auto t = static_cast<Eigen::Index>(frame.tracker_ids.size());
  if (frame.similarity.rows() == g && frame.similarity.cols() == t) return frame.similarity;
  storage.resize(g, t);
  return storage;
}

}  // namespace detail

}  // namespace moth
