// End-to-end check against TrackEval on real data: the AB3DMOT reference output on the KITTI
// tracking train split, evaluated with TrackEval's KITTI 2D-box protocol, must give the scores
// recorded in kitti-tracking/reference/ab3dmot/SCORES.md (table (b)).
//
// The KITTI preprocessing below is TrackEval's `Kitti2DBox` restated for this test (loading
// filters, distractor classes, DontCare regions, minimum height); the metrics are moth's.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "moth/eval/clear.hpp"
#include "moth/eval/hota.hpp"
#include "moth/eval/identity.hpp"
#include "moth/eval/matching.hpp"
#include "moth/eval/similarity.hpp"
#include "support/data_dir.hpp"

namespace {

struct Row {
  std::int64_t id = 0;
  int cls = 0;  // TrackEval's class ids: car 1, van 2, pedestrian 4, person 5
  int truncation = 0, occlusion = 0;
  moth::Box2 box;
};

struct FrameRows {
  std::vector<Row> rows;
  std::vector<moth::Box2> ignore;  // DontCare regions (ground truth only)
};

int class_id(std::string type) {
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (type == "car") return 1;
  if (type == "van") return 2;
  if (type == "pedestrian") return 4;
  if (type == "person") return 5;
  if (type == "dontcare") return 9;
  return 0;
}

// TrackEval's _load_simple_text_file for KITTI: DontCare rows become ignore regions, then rows
// of other classes and negative ids are dropped. Ground truth keeps car, van, pedestrian and
// person; tracker output keeps car and pedestrian.
std::vector<FrameRows> load(const std::filesystem::path& file, int num_frames, bool gt) {
  std::vector<FrameRows> frames(static_cast<std::size_t>(num_frames));
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> f;
    for (std::string tok; ls >> tok;) f.push_back(tok);
    if (f.size() < 10) continue;
    const auto t = static_cast<std::size_t>(std::stod(f[0]));
    const int cls = class_id(f[2]);
    const moth::Box2 box =
        moth::Box2::from_corners(std::stod(f[6]), std::stod(f[7]), std::stod(f[8]), std::stod(f[9]));
    if (gt && cls == 9) {
      frames.at(t).ignore.push_back(box);
      continue;
    }
    const bool valid = gt ? (cls == 1 || cls == 2 || cls == 4 || cls == 5) : (cls == 1 || cls == 4);
    const auto id = static_cast<std::int64_t>(std::stod(f[1]));
    if (!valid || id < 0) continue;
    Row r;
    r.id = id;
    r.cls = cls;
    r.truncation = static_cast<int>(std::stod(f[3]));
    r.occlusion = static_cast<int>(std::stod(f[4]));
    r.box = box;
    frames.at(t).rows.push_back(r);
  }
  return frames;
}

// TrackEval's Kitti2DBox.get_preprocessed_seq_data for one class.
moth::EvalSequence preprocess(const std::vector<FrameRows>& gt, const std::vector<FrameRows>& tr,
                              int cls) {
  const int distractor = cls == 1 ? 2 : 5;
  constexpr int kMaxOcclusion = 2, kMaxTruncation = 0;
  constexpr double kMinHeight = 25.0, eps = moth::kTrackEvalEps;
  moth::EvalSequence seq;
  for (std::size_t t = 0; t < gt.size(); ++t) {
    std::vector<Row> g, k;
    for (const Row& r : gt[t].rows)
      if (r.cls == cls || r.cls == distractor) g.push_back(r);
    for (const Row& r : tr[t].rows)
      if (r.cls == cls) k.push_back(r);
    std::vector<moth::Box2> gb, kb;
    for (const Row& r : g) gb.push_back(r.box);
    for (const Row& r : k) kb.push_back(r.box);
    const Eigen::MatrixXd sim = moth::box2_iou_similarity(gb, kb);

    std::vector<bool> remove(k.size(), false), matched(k.size(), false);
    if (!g.empty() && !k.empty()) {
      for (const auto& [row, col] : moth::match_above_threshold(sim, 0.5)) {
        matched[static_cast<std::size_t>(col)] = true;
        const Row& m = g[static_cast<std::size_t>(row)];
        if (m.cls == distractor || m.occlusion > kMaxOcclusion + eps ||
            m.truncation > kMaxTruncation + eps) {
          remove[static_cast<std::size_t>(col)] = true;
        }
      }
    }
    for (std::size_t j = 0; j < k.size(); ++j) {
      if (matched[j]) continue;
      const double height = k[j].box.max.y() - k[j].box.min.y();
      bool drop = height <= kMinHeight + eps;
      for (const moth::Box2& region : gt[t].ignore) {
        drop = drop || moth::trackeval_box_ioa(k[j].box, region) > 0.5 + eps;
      }
      remove[j] = remove[j] || drop;
    }
    moth::EvalFrame frame;
    std::vector<Eigen::Index> rows, cols;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g[i].occlusion <= kMaxOcclusion && g[i].truncation <= kMaxTruncation && g[i].cls == cls) {
        frame.gt_ids.push_back(g[i].id);
        rows.push_back(static_cast<Eigen::Index>(i));
      }
    }
    for (std::size_t j = 0; j < k.size(); ++j) {
      if (!remove[j]) {
        frame.tracker_ids.push_back(k[j].id);
        cols.push_back(static_cast<Eigen::Index>(j));
      }
    }
    frame.similarity.resize(static_cast<Eigen::Index>(rows.size()),
                            static_cast<Eigen::Index>(cols.size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j)
        frame.similarity(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            sim(rows[i], cols[j]);
    seq.frames.push_back(std::move(frame));
  }
  return seq;
}

struct Expected {
  const char* folder;
  int cls;
  double hota, det_a, ass_a, mota, motp, idf1;  // percent, 3 decimals
  std::int64_t idsw, frag, tp, fn, fp, mt, ml;
};

void check(const std::filesystem::path& root, const Expected& e) {
  std::ifstream seqmap(root / "evaluate_tracking.seqmap.train");
  std::vector<moth::HotaMetrics> hota;
  std::vector<moth::ClearMetrics> clear;
  std::vector<moth::IdentityMetrics> identity;
  std::string name, empty, start, end;
  while (seqmap >> name >> empty >> start >> end) {
    const int n = std::stoi(end);
    const auto gt = load(root / "label_02" / (name + ".txt"), n, true);
    const auto tr = load(root / "reference" / "ab3dmot" / e.folder / (name + ".txt"), n, false);
    const moth::EvalSequence seq = preprocess(gt, tr, e.cls);
    hota.push_back(moth::evaluate_hota(seq));
    clear.push_back(moth::evaluate_clear(seq));
    identity.push_back(moth::evaluate_identity(seq));
  }
  ASSERT_EQ(hota.size(), 10u);
  const moth::HotaMetrics h = moth::combine_hota(hota);
  const moth::ClearMetrics c = moth::combine_clear(clear);
  const moth::IdentityMetrics i = moth::combine_identity(identity);
  constexpr double kTol = 0.0005 + 1e-9;  // the reference is printed with 3 decimals
  EXPECT_NEAR(100 * moth::mean_over_alphas(h.hota), e.hota, kTol);
  EXPECT_NEAR(100 * moth::mean_over_alphas(h.det_a), e.det_a, kTol);
  EXPECT_NEAR(100 * moth::mean_over_alphas(h.ass_a), e.ass_a, kTol);
  EXPECT_NEAR(100 * c.mota, e.mota, e.mota < -100 ? 0.05 : kTol);
  EXPECT_NEAR(100 * c.motp, e.motp, kTol);
  EXPECT_NEAR(100 * i.idf1, e.idf1, kTol);
  EXPECT_EQ(c.id_switches, e.idsw);
  EXPECT_EQ(c.fragmentations, e.frag);
  EXPECT_EQ(c.tp, e.tp);
  EXPECT_EQ(c.fn, e.fn);
  EXPECT_EQ(c.fp, e.fp);
  EXPECT_EQ(c.mostly_tracked, e.mt);
  EXPECT_EQ(c.mostly_lost, e.ml);
}

TEST(TrackEvalKitti, Ab3dmotCarThresholded) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  check(data_path, {"Car_thresholded", 1, 72.143, 68.984, 75.585, 77.650, 87.757, 85.365, 30,
                    78, 13004, 2687, 790, 267, 27});
}

TEST(TrackEvalKitti, Ab3dmotPedestrianThresholded) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  check(data_path, {"Pedestrian_thresholded", 4, 40.202, 36.666, 44.339, 36.082, 63.664, 58.114,
                    12, 67, 819, 503, 330, 7, 12});
}

TEST(TrackEvalKitti, Ab3dmotCarRaw) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  check(data_path, {"Car", 1, 68.965, 64.742, 73.646, 69.906, 87.232, 80.271, 94, 144, 13536,
                    2155, 2473, 280, 17});
}

TEST(TrackEvalKitti, Ab3dmotPedestrianRaw) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  check(data_path, {"Pedestrian", 4, 13.630, 4.423, 42.157, -1028.5, 63.830, 9.770, 27, 83, 947,
                    375, 14517, 10, 6});
}

}  // namespace
