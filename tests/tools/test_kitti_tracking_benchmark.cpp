// moth's KITTI tracker on the shared PointRCNN detections must score higher than AB3DMOT's
// reference on the same sequences, on both protocols at once, with its output scored as written
// (no thresholding pass), and with no more identity switches. Reference numbers: SCORES.md of
// ../shared/data/kitti-tracking/reference/ab3dmot (TrackEval HOTA on AB3DMOT's thresholded
// output; AB3DMOT's 3D protocol on its raw output). Runs when the data is present.
#include <gtest/gtest.h>

#include <moth/eval/kitti.hpp>
#include <moth/eval/kitti_ab3dmot.hpp>
#include <moth/io/seqmap.hpp>
#include <sstream>
#include <moth/tools/kitti_tracking.hpp>

#include "support/data_dir.hpp"

namespace {

std::vector<moth::KittiSequenceData> track_all(const std::filesystem::path& kitti,
                                               const moth::KittiTrackingConfig& config) {
  std::vector<moth::KittiSequenceData> out;
  for (const auto& e : moth::io::read_seqmap(kitti / "evaluate_tracking.seqmap.train")) {
    std::vector<moth::io::KittiDetection> dets;
    for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
      auto d = moth::io::read_kitti_detections(kitti / "detections" / (std::string("pointrcnn_") + cls) /
                                               (e.name + ".txt"));
      dets.insert(dets.end(), d.begin(), d.end());
    }
    moth::KittiSequenceData s;
    s.entry = e;
    s.gt = moth::io::read_kitti_objects(kitti / "label_02" / (e.name + ".txt"));
    // Scored as written: through the result-file format moth-track writes (6 decimals). This
    // matters beyond rounding: AB3DMOT's evaluator re-averages each track's scores on every
    // recall pass and compares them with thresholds taken from the scores themselves, so
    // last-digit differences move tracks across thresholds (about 1.7 sAMOTA points for Car
    // between full-precision and written scores).
    std::ostringstream text;
    moth::io::write_kitti_objects(text, moth::track_kitti_sequence(dets, e.end_frame, config));
    s.tracker = moth::io::parse_kitti_objects(text.str(), e.name);
    out.push_back(std::move(s));
  }
  return out;
}

TEST(KittiTrackingBenchmark, DefaultsBeatAb3dmotOnBothProtocols) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const auto seqs = track_all(data_path, moth::KittiTrackingConfig::defaults());

  struct Hota {
    moth::KittiClass cls;
    double ab3dmot_hota;
    std::int64_t ab3dmot_idsw;
  };
  for (const Hota& ref : {Hota{moth::KittiClass::kCar, 72.143, 30}, Hota{moth::KittiClass::kPedestrian, 40.202, 12}}) {
    const auto r = moth::evaluate_trackeval_kitti(seqs, ref.cls);
    const double hota = 100.0 * moth::mean_over_alphas(r.hota.hota);
    std::printf("[ moth     ] %s: HOTA %.3f (AB3DMOT %.3f), IDSW %lld (AB3DMOT %lld)\n",
                std::string(moth::kitti_class_name(ref.cls)).c_str(), hota, ref.ab3dmot_hota,
                static_cast<long long>(r.clear.id_switches), static_cast<long long>(ref.ab3dmot_idsw));
    EXPECT_GT(hota, ref.ab3dmot_hota) << moth::kitti_class_name(ref.cls);
    EXPECT_LE(r.clear.id_switches, ref.ab3dmot_idsw) << moth::kitti_class_name(ref.cls);
  }
  struct ThreeD {
    moth::KittiClass cls;
    double ab3dmot_samota;
    std::int64_t ab3dmot_ids;
  };
  for (const ThreeD& ref : {ThreeD{moth::KittiClass::kCar, 87.75, 0}, ThreeD{moth::KittiClass::kPedestrian, 57.30, 1},
                            ThreeD{moth::KittiClass::kCyclist, 53.10, 0}}) {
    const auto r = moth::evaluate_ab3dmot_kitti(seqs, ref.cls);
    std::printf("[ moth     ] %s: sAMOTA %.2f (AB3DMOT %.2f), IDS %lld (AB3DMOT %lld)\n",
                std::string(moth::kitti_class_name(ref.cls)).c_str(), 100.0 * r.samota, ref.ab3dmot_samota,
                static_cast<long long>(r.best.id_switches), static_cast<long long>(ref.ab3dmot_ids));
    EXPECT_GT(100.0 * r.samota, ref.ab3dmot_samota) << moth::kitti_class_name(ref.cls);
    EXPECT_LE(r.best.id_switches, ref.ab3dmot_ids) << moth::kitti_class_name(ref.cls);
  }
}

TEST(KittiTrackingBenchmark, Ab3dmotSettingsReproduceAb3dmot) {
  // moth's tracker with AB3DMOT's published settings, plus its output rule (coasting tracks are
  // reported with the last detection's score), lands within half a point of AB3DMOT's own raw
  // output: evidence that the baseline comparison above is like for like.
  MOTH_REQUIRE_DATA("kitti-tracking");
  auto config = moth::KittiTrackingConfig::ab3dmot();
  for (auto& c : config.classes) {
    c.output.report_coasting = true;
    c.tracker.score = moth::TrackScore::kLastDetection;
  }
  const auto seqs = track_all(data_path, config);
  const auto car = moth::evaluate_trackeval_kitti(seqs, moth::KittiClass::kCar);
  EXPECT_NEAR(100.0 * moth::mean_over_alphas(car.hota.hota), 68.965, 0.5);  // AB3DMOT raw
  const auto car3d = moth::evaluate_ab3dmot_kitti(seqs, moth::KittiClass::kCar);
  EXPECT_NEAR(100.0 * car3d.samota, 87.75, 0.5);
  const auto cyc3d = moth::evaluate_ab3dmot_kitti(seqs, moth::KittiClass::kCyclist);
  EXPECT_NEAR(100.0 * cyc3d.samota, 53.10, 0.5);
}

}  // namespace
