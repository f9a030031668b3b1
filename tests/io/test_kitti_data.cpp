// The KITTI tracking readers on the shared real data (train split): every file parses, writing
// reproduces the files byte for byte, and the counts and rules stated in the data README and
// reference/ab3dmot/SCORES.md hold. Skips when the shared data folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <moth/io/kitti.hpp>
#include <moth/io/seqmap.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/data_dir.hpp"

namespace {

namespace fs = std::filesystem;
using moth::io::KittiDetection;
using moth::io::KittiObject;

// SCORES.md, "Split": the sequences and their frame counts.
const std::vector<std::pair<std::string, int>> kSequences{
    {"0000", 154}, {"0002", 233}, {"0003", 144}, {"0004", 314}, {"0005", 297},
    {"0007", 800}, {"0009", 803}, {"0011", 373}, {"0017", 145}, {"0020", 837}};
const std::array<std::string, 3> kClasses{"Car", "Pedestrian", "Cyclist"};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

template <class Record>
std::string to_text(const std::vector<Record>& v, int decimals) {
  std::ostringstream os;
  if constexpr (std::is_same_v<Record, KittiObject>) {
    moth::io::write_kitti_objects(os, v, decimals);
  } else {
    moth::io::write_kitti_detections(os, v, decimals);
  }
  return os.str();
}

std::set<moth::TrackId> track_ids(const std::vector<KittiObject>& v) {
  std::set<moth::TrackId> ids;
  for (const auto& o : v) ids.insert(o.track_id);
  return ids;
}

TEST(KittiData, SeqmapMatchesTheSplitTable) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const fs::path path = data_path / "evaluate_tracking.seqmap.train";
  const auto seqmap = moth::io::read_seqmap(path);
  ASSERT_EQ(seqmap.size(), 10u);
  int total = 0;
  for (std::size_t i = 0; i < seqmap.size(); ++i) {
    EXPECT_EQ(seqmap[i].name, kSequences[i].first);
    EXPECT_EQ(seqmap[i].first_frame, 0);
    EXPECT_EQ(seqmap[i].num_frames(), kSequences[i].second) << seqmap[i].name;
    total += seqmap[i].num_frames();
  }
  EXPECT_EQ(total, 4100);
  std::ostringstream os;
  moth::io::write_seqmap(os, seqmap);
  EXPECT_EQ(os.str(), slurp(path));
}

TEST(KittiData, LabelsParseRoundTripAndMatchTheEvaluatorsCounts) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const std::set<std::string> kitti_types{"Car",     "Van",  "Truck", "Pedestrian", "Person_sitting",
                                          "Cyclist", "Tram", "Misc",  "DontCare"};
  std::map<std::string, int> objects;                            // per type
  std::map<std::string, std::set<std::pair<std::string, moth::TrackId>>> tracks;  // per type
  for (const auto& [seq, frames] : kSequences) {
    const fs::path path = data_path / "label_02" / (seq + ".txt");
    const auto labels = moth::io::read_kitti_objects(path);
    ASSERT_FALSE(labels.empty()) << seq;
    int max_frame = 0;
    for (const KittiObject& o : labels) {
      EXPECT_TRUE(kitti_types.count(o.type)) << o.type;
      EXPECT_FALSE(o.score.has_value());
      EXPECT_GE(o.frame, 0);
      EXPECT_LT(o.frame, frames) << seq;
      max_frame = std::max(max_frame, o.frame);
      EXPECT_EQ(o.type == "DontCare", o.track_id == -1) << seq << " frame " << o.frame;
      EXPECT_EQ(o.class_id, moth::io::kitti_class_from_type(o.type));
      ++objects[o.type];
      tracks[o.type].insert({seq, o.track_id});
    }
    // The README / SCORES.md: frames 0 to N-1; the last frame has labels in every sequence.
    EXPECT_EQ(max_frame, frames - 1) << seq;
    // Labels are written as "%d %d %s %d %d %f ...": the writer reproduces them exactly.
    EXPECT_EQ(to_text(labels, 6), slurp(path)) << seq;
    EXPECT_EQ(moth::io::group_by_frame(labels, frames).size(), static_cast<std::size_t>(frames));
  }
  // SCORES.md (a), "GT objs / GT tracks": Car counts Van too (the evaluator's car class).
  EXPECT_EQ(objects["Car"] + objects["Van"], 19751);
  EXPECT_EQ(objects["Pedestrian"] + objects["Person_sitting"], 1346);
  EXPECT_EQ(objects["Cyclist"], 529);
  EXPECT_EQ(tracks["Car"].size() + tracks["Van"].size(), 426u);
  EXPECT_EQ(tracks["Pedestrian"].size(), 25u);
  EXPECT_EQ(tracks["Cyclist"].size(), 9u);
}

TEST(KittiData, DetectionsParseRoundTripAndStayInTheirSequences) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  for (std::size_t c = 0; c < kClasses.size(); ++c) {
    const int type_id = *moth::io::kitti_type_id_from_class(
        moth::io::kitti_class_from_type(kClasses[c]));
    for (const auto& [seq, frames] : kSequences) {
      const fs::path path = data_path / "detections" / ("pointrcnn_" + kClasses[c]) / (seq + ".txt");
      const auto dets = moth::io::read_kitti_detections(path);
      ASSERT_FALSE(dets.empty()) << path;
      for (const KittiDetection& d : dets) {
        EXPECT_EQ(d.type_id, type_id);
        EXPECT_GE(d.frame, 0);
        EXPECT_LT(d.frame, frames) << path;
      }
      EXPECT_EQ(to_text(dets, 4), slurp(path)) << path;
    }
  }
}

struct ClassFacts {
  std::size_t raw_lines, raw_tracks, thr_lines, thr_tracks;
  double threshold;
  std::set<std::string> empty_thresholded;
};

TEST(KittiData, Ab3dmotReferenceMatchesScoresMd) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const std::array<ClassFacts, 3> facts{{
      {21967, 1244, 17621, 464, 3.240738, {"0017"}},
      {17344, 3166, 1185, 65, 2.683133, {}},
      {1607, 141, 254, 6, 3.645319, {"0002", "0003", "0005", "0009", "0011", "0020"}},
  }};
  const fs::path ref = data_path / "reference" / "ab3dmot";
  std::map<moth::TrackId, std::string> owner;  // track id -> "class/seq"
  for (std::size_t c = 0; c < kClasses.size(); ++c) {
    const ClassFacts& f = facts[c];
    std::size_t raw_lines = 0, thr_lines = 0;
    std::set<moth::TrackId> raw_ids, thr_ids;
    for (const auto& [seq, frames] : kSequences) {
      const fs::path raw_path = ref / kClasses[c] / (seq + ".txt");
      const fs::path thr_path = ref / (kClasses[c] + "_thresholded") / (seq + ".txt");
      const auto raw = moth::io::read_kitti_objects(raw_path);
      const auto thr = moth::io::read_kitti_objects(thr_path);
      raw_lines += raw.size();
      thr_lines += thr.size();
      EXPECT_EQ(thr.empty(), f.empty_thresholded.count(seq) == 1) << thr_path;
      for (const auto& o : raw) {
        EXPECT_EQ(o.type, kClasses[c]);
        ASSERT_TRUE(o.score.has_value());
        EXPECT_LT(o.frame, frames);
        raw_ids.insert(o.track_id);
        // Ids are unique across sequences and classes (AB3DMOT's global counter).
        const std::string where = kClasses[c] + "/" + seq;
        const auto [it, fresh] = owner.emplace(o.track_id, where);
        EXPECT_TRUE(fresh || it->second == where) << o.track_id << " in " << where << " and "
                                                  << it->second;
      }
      // Raw output is "%d %d %s 0 0 %f ...": reproduced byte for byte.
      EXPECT_EQ(to_text(raw, 6), slurp(raw_path)) << raw_path;

      // trk_conf_threshold.py: a track survives iff its mean score >= the class threshold, and
      // its lines are the raw lines rewritten with 2 decimals.
      std::map<moth::TrackId, std::pair<double, int>> sums;
      std::map<std::pair<int, moth::TrackId>, const KittiObject*> by_key;
      for (const auto& o : raw) {
        sums[o.track_id].first += *o.score;
        ++sums[o.track_id].second;
        by_key[{o.frame, o.track_id}] = &o;
      }
      std::size_t kept_lines = 0;
      std::set<moth::TrackId> kept;
      for (const auto& [id, s] : sums) {
        if (s.first / s.second >= f.threshold) {
          kept.insert(id);
          kept_lines += static_cast<std::size_t>(s.second);
        }
      }
      EXPECT_EQ(track_ids(thr), kept) << thr_path;
      EXPECT_EQ(thr.size(), kept_lines) << thr_path;
      for (const auto& t : thr) {
        thr_ids.insert(t.track_id);
        const auto it = by_key.find({t.frame, t.track_id});
        ASSERT_NE(it, by_key.end()) << thr_path << " frame " << t.frame << " id " << t.track_id;
        const KittiObject& r = *it->second;
        constexpr double kHalfCent = 0.005 + 1e-9;
        EXPECT_EQ(t.type, r.type);
        EXPECT_NEAR(t.alpha, r.alpha, kHalfCent);
        EXPECT_NEAR(t.box2d.min.x(), r.box2d.min.x(), kHalfCent);
        EXPECT_NEAR(t.box2d.max.y(), r.box2d.max.y(), kHalfCent);
        EXPECT_NEAR(t.box3d.z, r.box3d.z, kHalfCent);
        EXPECT_NEAR(t.box3d.ry, r.box3d.ry, kHalfCent);
        EXPECT_NEAR(*t.score, *r.score, kHalfCent);
      }
    }
    EXPECT_EQ(raw_lines, f.raw_lines) << kClasses[c];
    EXPECT_EQ(raw_ids.size(), f.raw_tracks) << kClasses[c];
    EXPECT_EQ(thr_lines, f.thr_lines) << kClasses[c];
    EXPECT_EQ(thr_ids.size(), f.thr_tracks) << kClasses[c];
  }
}

/// The merge as combine_trk_cat.py does it on text: Car, Pedestrian, Cyclist lines concatenated
/// and stably sorted by the integer in the first column.
std::string merge_lines(const std::array<std::string, 3>& texts) {
  std::vector<std::pair<int, std::string>> lines;
  for (const std::string& text : texts) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      int frame = 0;
      std::from_chars(line.data(), line.data() + line.size(), frame);
      lines.emplace_back(frame, line);
    }
  }
  std::stable_sort(lines.begin(), lines.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out;
  for (const auto& l : lines) out += l.second + "\n";
  return out;
}

TEST(KittiData, Ab3dmotMergeReproducesTheCombinedLineOrder) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const fs::path ref = data_path / "reference" / "ab3dmot";
  for (const auto& [seq, frames] : kSequences) {
    std::array<std::vector<KittiObject>, 3> parts;
    std::array<std::string, 3> texts;
    for (std::size_t c = 0; c < 3; ++c) {
      const fs::path p = ref / kClasses[c] / (seq + ".txt");
      parts[c] = moth::io::read_kitti_objects(p);
      texts[c] = slurp(p);
    }
    const auto merged = moth::io::merge_ab3dmot_classes(parts[0], parts[1], parts[2]);
    ASSERT_EQ(merged.size(), parts[0].size() + parts[1].size() + parts[2].size());
    // Frames ascend; inside a frame, Car then Pedestrian then Cyclist; each class keeps its
    // file order.
    for (std::size_t i = 1; i < merged.size(); ++i) {
      ASSERT_LE(merged[i - 1].frame, merged[i].frame);
      if (merged[i - 1].frame == merged[i].frame) {
        const auto rank = [](const KittiObject& o) {
          return std::find(kClasses.begin(), kClasses.end(), o.type) - kClasses.begin();
        };
        ASSERT_LE(rank(merged[i - 1]), rank(merged[i]));
      }
    }
    for (std::size_t c = 0; c < 3; ++c) {
      std::vector<KittiObject> only;
      std::copy_if(merged.begin(), merged.end(), std::back_inserter(only),
                   [&](const KittiObject& o) { return o.type == kClasses[c]; });
      EXPECT_EQ(only, parts[c]);
    }
    // Raw files are in the writer's own format, so the merged records written out equal the
    // text-level merge (what the evaluators read) byte for byte.
    std::ostringstream os;
    moth::io::write_kitti_objects(os, merged);
    EXPECT_EQ(os.str(), merge_lines(texts)) << seq;
  }
}

TEST(KittiData, WholeDataSetLoads) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const auto start = std::chrono::steady_clock::now();
  std::size_t records = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data_path)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".txt") continue;
    if (entry.path().parent_path().filename().string().rfind("pointrcnn_", 0) == 0) {
      records += moth::io::read_kitti_detections(entry.path()).size();
    } else {
      records += moth::io::read_kitti_objects(entry.path()).size();
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("records", static_cast<int>(records));
  RecordProperty("load_ms", static_cast<int>(seconds * 1000.0));
  // Labels 31985 + detections 37137 + reference results 59978 lines (wc -l of the folders).
  EXPECT_EQ(records, 31985u + 37137u + 59978u);
  // The load time is recorded, not asserted: speed is measured by benchmarks, not unit tests.
}

}  // namespace
