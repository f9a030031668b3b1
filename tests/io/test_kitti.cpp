// KITTI label/result and detection formats: round trips on random records, byte-stable output,
// tolerant whitespace handling, and one error case per validation rule (file, line, reason).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <moth/io/kitti.hpp>
#include <moth/io/seqmap.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace moth::io {

// Readable failure output for records (found by GoogleTest through ADL).
void PrintTo(const KittiObject& o, std::ostream* os) {
  std::ostringstream line;
  write_kitti_objects(line, std::vector<KittiObject>{o}, 17);
  *os << "{class " << o.class_id << "} " << line.str();
}
void PrintTo(const KittiDetection& d, std::ostream* os) {
  std::ostringstream line;
  write_kitti_detections(line, std::vector<KittiDetection>{d}, 17);
  *os << "{class " << d.class_id << "} " << line.str();
}

}  // namespace moth::io

namespace {

using moth::io::KittiBox3;
using moth::io::KittiDetection;
using moth::io::KittiObject;

// A line as AB3DMOT writes it (first line of its Car/0000 result).
constexpr std::string_view kResultLine =
    "0 1 Car 0 0 -1.786700 298.312500 165.180000 458.229200 293.439100 1.960500 1.813700 "
    "4.754900 -4.572000 1.843500 13.530800 -2.112500 8.298100";
// A DontCare label line, with KITTI's sentinels.
constexpr std::string_view kDontCareLine =
    "0 -1 DontCare -1 -1 -10.000000 219.310000 188.490000 245.500000 218.560000 -1000.000000 "
    "-1000.000000 -1000.000000 -10.000000 -1.000000 -1.000000 -1.000000";
constexpr std::string_view kDetectionLine =
    "0,2,298.3125,165.1800,458.2292,293.4391,8.2981,1.9605,1.8137,4.7549,-4.5720,1.8435,"
    "13.5308,-2.1125,-1.7867";

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / ("moth_kitti_" + name);
}

void write_file(const std::filesystem::path& p, std::string_view text) {
  std::ofstream out(p, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

std::string message_of(const auto& f) {
  try {
    f();
  } catch (const moth::InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument thrown>";
}

/// `v` rounded to `decimals` decimals (the nearest double to k / 10^decimals).
double round_to(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

/// Random value with exactly `decimals` decimals.
double quantised(std::mt19937& rng, double lo, double hi, int decimals) {
  std::uniform_real_distribution<double> u(lo, hi);
  return round_to(u(rng), decimals);
}

KittiObject random_object(std::mt19937& rng, int decimals) {
  static const std::array<std::string, 9> kTypes{"Car",  "Van",  "Truck",   "Pedestrian",
                                                 "Person_sitting", "Cyclist", "Tram", "Misc",
                                                 "DontCare"};
  const auto q = [&](double lo, double hi) { return quantised(rng, lo, hi, decimals); };
  KittiObject o;
  o.frame = std::uniform_int_distribution<int>(0, 1000)(rng);
  o.type = kTypes[std::uniform_int_distribution<std::size_t>(0, kTypes.size() - 1)(rng)];
  o.class_id = moth::io::kitti_class_from_type(o.type);
  const bool dont_care = o.type == "DontCare";
  o.track_id = dont_care ? -1 : std::uniform_int_distribution<moth::TrackId>(0, 5000)(rng);
  o.truncated = dont_care ? -1.0 : std::uniform_int_distribution<int>(0, 2)(rng);
  o.occluded = dont_care ? -1 : std::uniform_int_distribution<int>(0, 3)(rng);
  o.alpha = dont_care ? -10.0 : q(-3.2, 3.2);
  const double x1 = q(0, 1200), y1 = q(0, 370);
  o.box2d = moth::Box2::from_corners(x1, y1, round_to(x1 + q(0, 200), decimals),
                                     round_to(y1 + q(0, 200), decimals));
  if (dont_care) {
    o.box3d = KittiBox3{-1000, -1000, -1000, -10, -1, -1, -1};
  } else {
    o.box3d = KittiBox3{q(0.5, 4), q(0.3, 3), q(0.3, 15), q(-40, 40), q(-3, 3), q(0, 80),
                        q(-3.2, 3.2)};
  }
  if (std::bernoulli_distribution(0.7)(rng)) o.score = q(-5, 30);
  return o;
}

KittiDetection random_detection(std::mt19937& rng, int decimals) {
  const auto q = [&](double lo, double hi) { return quantised(rng, lo, hi, decimals); };
  KittiDetection d;
  d.frame = std::uniform_int_distribution<int>(0, 1000)(rng);
  d.type_id = std::uniform_int_distribution<int>(1, 3)(rng);
  d.class_id = *moth::io::kitti_class_from_type_id(d.type_id);
  const double x1 = q(0, 1200), y1 = q(0, 370);
  d.box2d = moth::Box2::from_corners(x1, y1, round_to(x1 + q(0, 200), decimals),
                                     round_to(y1 + q(0, 200), decimals));
  d.score = q(-3, 20);
  d.box3d = KittiBox3{q(0.5, 4), q(0.3, 3), q(0.3, 15), q(-40, 40), q(-3, 3), q(0, 80),
                      q(-3.2, 3.2)};
  d.alpha = q(-3.2, 3.2);
  return d;
}

std::string to_text(const std::vector<KittiObject>& v, int decimals = 6) {
  std::ostringstream os;
  moth::io::write_kitti_objects(os, v, decimals);
  return os.str();
}

std::string to_text(const std::vector<KittiDetection>& v, int decimals = 4) {
  std::ostringstream os;
  moth::io::write_kitti_detections(os, v, decimals);
  return os.str();
}

TEST(KittiObjects, ParsesEveryField) {
  const auto v = moth::io::parse_kitti_objects(std::string(kResultLine) + "\n" +
                                               std::string(kDontCareLine) + "\n");
  ASSERT_EQ(v.size(), 2u);
  const KittiObject& o = v[0];
  EXPECT_EQ(o.frame, 0);
  EXPECT_EQ(o.track_id, 1);
  EXPECT_EQ(o.type, "Car");
  EXPECT_EQ(o.class_id, moth::classes::kCar);
  EXPECT_EQ(o.truncated, 0.0);
  EXPECT_EQ(o.occluded, 0);
  EXPECT_EQ(o.alpha, -1.7867);
  EXPECT_EQ(o.box2d, moth::Box2::from_corners(298.3125, 165.18, 458.2292, 293.4391));
  EXPECT_EQ(o.box3d, (KittiBox3{1.9605, 1.8137, 4.7549, -4.572, 1.8435, 13.5308, -2.1125}));
  ASSERT_TRUE(o.score.has_value());
  EXPECT_EQ(*o.score, 8.2981);
  const KittiObject& dc = v[1];
  EXPECT_EQ(dc.type, "DontCare");
  EXPECT_EQ(dc.class_id, moth::kUnknownClass);
  EXPECT_EQ(dc.track_id, -1);
  EXPECT_EQ(dc.occluded, -1);
  EXPECT_EQ(dc.box3d.h, -1000.0);
  EXPECT_FALSE(dc.score.has_value());
}

TEST(KittiObjects, ClassMapping) {
  using moth::io::kitti_class_from_type;
  EXPECT_EQ(kitti_class_from_type("Pedestrian"), moth::classes::kPerson);
  EXPECT_EQ(kitti_class_from_type("Car"), moth::classes::kCar);
  EXPECT_EQ(kitti_class_from_type("Cyclist"), moth::classes::kCyclist);
  for (const char* t : {"Van", "Truck", "Person_sitting", "Tram", "Misc", "DontCare", "Person"}) {
    EXPECT_EQ(kitti_class_from_type(t), moth::kUnknownClass) << t;
  }
  for (const moth::ClassId c :
       {moth::classes::kPerson, moth::classes::kCar, moth::classes::kCyclist}) {
    const auto name = moth::io::kitti_type_name(c);
    ASSERT_TRUE(name.has_value());
    EXPECT_EQ(kitti_class_from_type(*name), c);
    const auto id = moth::io::kitti_type_id_from_class(c);
    ASSERT_TRUE(id.has_value());
    EXPECT_EQ(moth::io::kitti_class_from_type_id(*id), c);
  }
  EXPECT_EQ(moth::io::kitti_type_id_from_class(moth::classes::kPerson), 1);
  EXPECT_EQ(moth::io::kitti_type_id_from_class(moth::classes::kCar), 2);
  EXPECT_EQ(moth::io::kitti_type_id_from_class(moth::classes::kCyclist), 3);
  EXPECT_FALSE(moth::io::kitti_type_name(moth::classes::kDrone).has_value());
  EXPECT_FALSE(moth::io::kitti_class_from_type_id(0).has_value());
  EXPECT_FALSE(moth::io::kitti_class_from_type_id(4).has_value());
}

TEST(KittiObjects, RandomRoundTripIsExact) {
  std::mt19937 rng(7);
  for (const int decimals : {6, 2, 9}) {
    std::vector<KittiObject> v;
    for (int i = 0; i < 300; ++i) v.push_back(random_object(rng, decimals));
    const std::string text = to_text(v, decimals);
    EXPECT_EQ(moth::io::parse_kitti_objects(text), v) << "decimals " << decimals;
    // Writing again gives the same bytes: the format is stable.
    EXPECT_EQ(to_text(moth::io::parse_kitti_objects(text), decimals), text);
  }
}

TEST(KittiObjects, RoundTripOfUnquantisedValuesIsWithinHalfAUnitOfTheLastDecimal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<KittiObject> v;
  for (int i = 0; i < 200; ++i) {
    KittiObject o = random_object(rng, 6);
    if (o.type == "DontCare") continue;
    o.alpha = u(rng);
    o.box3d.x = u(rng);
    o.box3d.ry = u(rng);
    o.score = u(rng);
    v.push_back(o);
  }
  const auto back = moth::io::parse_kitti_objects(to_text(v));
  ASSERT_EQ(back.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_NEAR(back[i].alpha, v[i].alpha, 0.5e-6 + 1e-12);
    EXPECT_NEAR(back[i].box3d.x, v[i].box3d.x, 0.5e-6 + 1e-12);
    EXPECT_NEAR(back[i].box3d.ry, v[i].box3d.ry, 0.5e-6 + 1e-12);
    EXPECT_NEAR(*back[i].score, *v[i].score, 0.5e-6 + 1e-12);
  }
}

TEST(KittiObjects, WritesAb3dmotAndLabelLinesByteForByte) {
  const std::string text = std::string(kResultLine) + "\n" + std::string(kDontCareLine) + "\n";
  EXPECT_EQ(to_text(moth::io::parse_kitti_objects(text)), text);
}

TEST(KittiObjects, ToleratesCrlfBlankLinesAndSurroundingWhitespace) {
  const std::string clean = std::string(kResultLine) + "\n" + std::string(kDontCareLine) + "\n";
  const auto expected = moth::io::parse_kitti_objects(clean);
  std::string messy = "\r\n   \t\r\n  " + std::string(kResultLine) + "  \t\r\n\n\n";
  std::string dc(kDontCareLine);
  for (std::size_t p = dc.find(' '); p != std::string::npos; p = dc.find(' ', p + 3)) {
    dc.replace(p, 1, " \t ");  // runs of mixed separators
  }
  messy += dc;  // no final newline
  EXPECT_EQ(moth::io::parse_kitti_objects(messy), expected);
  const auto path = temp_path("crlf.txt");
  write_file(path, messy);
  EXPECT_EQ(moth::io::read_kitti_objects(path), expected);
}

TEST(KittiObjects, EmptyAndBlankFilesAreValid) {
  EXPECT_TRUE(moth::io::parse_kitti_objects("").empty());
  EXPECT_TRUE(moth::io::parse_kitti_objects("\n \r\n\t\n").empty());
  const auto path = temp_path("empty.txt");
  write_file(path, "");
  EXPECT_TRUE(moth::io::read_kitti_objects(path).empty());
  EXPECT_TRUE(moth::io::read_kitti_detections(path).empty());
  EXPECT_EQ(to_text(std::vector<KittiObject>{}), "");
}

/// Replaces whitespace-separated field `i` (0-based) of `line`.
std::string with_field(std::string_view line, std::size_t i, const std::string& value,
                       char sep = ' ') {
  std::vector<std::string> f;
  std::string cur;
  for (const char c : line) {
    if (c == sep) {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  f.at(i) = value;
  std::string out;
  for (std::size_t k = 0; k < f.size(); ++k) out += (k ? std::string(1, sep) : "") + f[k];
  return out;
}

struct BadLine {
  std::string line;
  std::string reason;  // expected substring of the message
};

TEST(KittiObjects, EveryMalformedLineNamesFileLineAndReason) {
  const std::string good(kResultLine);
  const std::vector<BadLine> cases{
      {good.substr(0, good.rfind(' ', good.rfind(' ') - 1)), "found 16"},
      {good + " 1.0", "expected 17 fields (label format) or 18"},
      {with_field(good, 0, "abc"), "field 1 (frame) = 'abc' is not an integer"},
      {with_field(good, 0, "1.5"), "field 1 (frame) = '1.5' is not an integer"},
      {with_field(good, 0, "-1"), "frame = -1 is negative; allowed >= 0"},
      {with_field(good, 0, "99999999999"), "field 1 (frame) = 99999999999 is out of range"},
      {with_field(good, 1, "x"), "field 2 (track_id) = 'x' is not an integer"},
      {with_field(good, 1, "-2"), "track_id = -2 is out of range; allowed >= -1"},
      {with_field(good, 3, "3"), "truncated = 3 is out of range; allowed [-1, 2]"},
      {with_field(good, 4, "1.5"), "field 5 (occluded) = '1.5' is not an integer in [-1, 3]"},
      {with_field(good, 4, "4"), "field 5 (occluded) = '4' is not an integer in [-1, 3]"},
      {with_field(good, 5, "--1"), "field 6 (alpha) = '--1' is not a number"},
      {with_field(good, 6, "12a"), "field 7 (x1) = '12a' is not a number"},
      {with_field(good, 6, "+12"), "field 7 (x1) = '+12' is not a number"},
      {with_field(good, 9, "nan"), "field 10 (y2) = 'nan' is not finite"},
      {with_field(good, 13, "inf"), "field 14 (x) = 'inf' is not finite"},
      {with_field(good, 17, "-infinity"), "field 18 (score) = '-infinity' is not finite"},
      {with_field(good, 14, "1e999"), "field 15 (y) = '1e999' is out of the range of a double"},
      {with_field(good, 8, "100"), "2D box has negative width: x2 = 100 < x1 = 298.3125"},
      {with_field(good, 9, "1"), "2D box has negative height: y2 = 1 < y1 = 165.18"},
      {with_field(good, 10, "-1"), "3D box size h = -1 is negative"},
      {with_field(good, 11, "-0.5"), "3D box size w = -0.5 is negative"},
      {with_field(good, 12, "-2"), "3D box size l = -2 is negative"},
  };
  const auto path = temp_path("bad_objects.txt");
  for (const BadLine& c : cases) {
    // The bad line is line 4: after a good line, a blank line and a DontCare line.
    const std::string text = good + "\n\n" + std::string(kDontCareLine) + "\r\n" + c.line + "\n" +
                             good + "\n";
    write_file(path, text);
    const std::string msg = message_of([&] { (void)moth::io::read_kitti_objects(path); });
    EXPECT_NE(msg.find(path.string() + ":4: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.reason), std::string::npos) << "expected '" << c.reason << "' in: " << msg;
    const std::string msg2 =
        message_of([&] { (void)moth::io::parse_kitti_objects(text, "memory.txt"); });
    EXPECT_NE(msg2.find("memory.txt:4: "), std::string::npos) << msg2;
  }
}

TEST(KittiObjects, NegativeSizesAreOnlyAllowedForDontCare) {
  const std::string dc_as_van = with_field(kDontCareLine, 2, "Van");
  const std::string msg = message_of([&] { (void)moth::io::parse_kitti_objects(dc_as_van); });
  EXPECT_NE(msg.find("<text>:1: 3D box size h = -1000 is negative"), std::string::npos) << msg;
}

TEST(KittiObjects, MissingFileIsNamed) {
  const auto path = temp_path("does_not_exist/none.txt");
  const std::string msg = message_of([&] { (void)moth::io::read_kitti_objects(path); });
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  const auto dir = std::filesystem::path(::testing::TempDir());
  const std::string msg2 = message_of([&] { (void)moth::io::read_kitti_detections(dir); });
  EXPECT_NE(msg2.find("directory"), std::string::npos) << msg2;
}

TEST(KittiObjects, WriterRejectsBadRecordsAndPaths) {
  std::mt19937 rng(3);
  std::vector<KittiObject> v;
  for (int i = 0; i < 5; ++i) v.push_back(random_object(rng, 6));
  v[3].type = "Car";
  v[3].class_id = moth::classes::kCar;
  v[3].box3d = KittiBox3{1.5, 1.6, 4.0, 1, 2, 10, 0.1};

  auto bad = v;
  bad[3].box3d.x = std::nan("");
  EXPECT_NE(to_text(v).size(), 0u);
  std::string msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("write_kitti_objects: records[3]: 3D box has a non-finite field"),
            std::string::npos)
      << msg;
  bad = v;
  bad[3].class_id = moth::classes::kPerson;
  msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("records[3]: class_id = 0 disagrees with type 'Car'"), std::string::npos)
      << msg;
  bad = v;
  bad[3].type = "Big car";
  bad[3].class_id = moth::kUnknownClass;
  msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("records[3]: type 'Big car' is not a single non-empty token"),
            std::string::npos)
      << msg;
  bad = v;
  bad[3].type.clear();
  bad[3].class_id = moth::classes::kDrone;
  msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("records[3]: type is empty and class_id = 5 has no KITTI type name"),
            std::string::npos)
      << msg;
  bad[3].class_id = moth::classes::kCar;  // empty type: written with the class's KITTI name
  EXPECT_EQ(moth::io::parse_kitti_objects(to_text(bad))[3], v[3]);
  msg = message_of([&] { (void)to_text(v, 18); });
  EXPECT_NE(msg.find("decimals = 18 is out of range; allowed [0, 17]"), std::string::npos) << msg;

  const auto path = temp_path("no_such_dir/out.txt");
  msg = message_of([&] { moth::io::write_kitti_objects(path, v); });
  EXPECT_NE(msg.find("cannot open '" + path.string() + "' for writing"), std::string::npos) << msg;

  // A file written through the path overload reads back equal.
  const auto ok = temp_path("written.txt");
  moth::io::write_kitti_objects(ok, v);
  EXPECT_EQ(moth::io::read_kitti_objects(ok), v);
}

TEST(KittiDetections, ParsesEveryField) {
  const auto v = moth::io::parse_kitti_detections(kDetectionLine);
  ASSERT_EQ(v.size(), 1u);
  const KittiDetection& d = v[0];
  EXPECT_EQ(d.frame, 0);
  EXPECT_EQ(d.type_id, 2);
  EXPECT_EQ(d.class_id, moth::classes::kCar);
  EXPECT_EQ(d.box2d, moth::Box2::from_corners(298.3125, 165.18, 458.2292, 293.4391));
  EXPECT_EQ(d.score, 8.2981);
  EXPECT_EQ(d.box3d, (KittiBox3{1.9605, 1.8137, 4.7549, -4.572, 1.8435, 13.5308, -2.1125}));
  EXPECT_EQ(d.alpha, -1.7867);
  EXPECT_EQ(to_text(v), std::string(kDetectionLine) + "\n");
}

TEST(KittiDetections, RandomRoundTripIsExact) {
  std::mt19937 rng(5);
  for (const int decimals : {4, 6}) {
    std::vector<KittiDetection> v;
    for (int i = 0; i < 300; ++i) v.push_back(random_detection(rng, decimals));
    const std::string text = to_text(v, decimals);
    EXPECT_EQ(moth::io::parse_kitti_detections(text), v);
    EXPECT_EQ(to_text(moth::io::parse_kitti_detections(text), decimals), text);
    const auto path = temp_path("dets.txt");
    moth::io::write_kitti_detections(path, v, decimals);
    EXPECT_EQ(moth::io::read_kitti_detections(path), v);
  }
}

TEST(KittiDetections, ToleratesSpacesCrlfAndBlankLines) {
  std::string spaced;
  for (const char c : kDetectionLine) spaced += c == ',' ? std::string(" , ") : std::string(1, c);
  const std::string text = "\r\n" + spaced + " \r\n\r\n \t" + std::string(kDetectionLine);
  const auto v = moth::io::parse_kitti_detections(text);
  const auto one = moth::io::parse_kitti_detections(kDetectionLine);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], one[0]);
  EXPECT_EQ(v[1], one[0]);
}

TEST(KittiDetections, EveryMalformedLineNamesFileLineAndReason) {
  const std::string good(kDetectionLine);
  const std::vector<BadLine> cases{
      {good.substr(0, good.rfind(',')), "expected 15 comma-separated fields, found 14"},
      {good + ",1", "expected 15 comma-separated fields, found 16"},
      {good + ",", "found 16"},
      {with_field(good, 0, "-3", ','), "frame = -3 is negative; allowed >= 0"},
      {with_field(good, 0, "a", ','), "field 1 (frame) = 'a' is not an integer"},
      {with_field(good, 1, "4", ','), "type_id = 4 is unknown; allowed 1 (Pedestrian), 2 (Car)"},
      {with_field(good, 1, "0", ','), "type_id = 0 is unknown"},
      {with_field(good, 1, "2.0", ','), "field 2 (type_id) = '2.0' is not an integer"},
      {with_field(good, 2, "", ','), "field 3 (x1) is empty"},
      {with_field(good, 6, "high", ','), "field 7 (score) = 'high' is not a number"},
      {with_field(good, 6, "nan", ','), "field 7 (score) = 'nan' is not finite"},
      {with_field(good, 14, "inf", ','), "field 15 (alpha) = 'inf' is not finite"},
      {with_field(good, 4, "1.0", ','), "2D box has negative width"},
      {with_field(good, 5, "1.0", ','), "2D box has negative height"},
      {with_field(good, 7, "-1.9605", ','), "3D box size h = -1.9605 is negative"},
      {with_field(good, 9, "-0.1", ','), "3D box size l = -0.1 is negative"},
      {"0 2 298.3 165.1 458.2", "expected 15 comma-separated fields, found 1"},
  };
  const auto path = temp_path("bad_detections.txt");
  for (const BadLine& c : cases) {
    const std::string text = good + "\r\n" + good + "\n\n" + c.line + "\n";
    write_file(path, text);
    const std::string msg = message_of([&] { (void)moth::io::read_kitti_detections(path); });
    EXPECT_NE(msg.find(path.string() + ":4: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.reason), std::string::npos) << "expected '" << c.reason << "' in: " << msg;
  }
}

TEST(KittiDetections, WriterRejectsBadRecords) {
  std::mt19937 rng(9);
  std::vector<KittiDetection> v{random_detection(rng, 4), random_detection(rng, 4)};
  auto bad = v;
  bad[1].type_id = 7;
  std::string msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("write_kitti_detections: records[1]: type_id = 7 is unknown"),
            std::string::npos)
      << msg;
  bad = v;
  bad[1].type_id = 1;
  bad[1].class_id = moth::classes::kCar;
  msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("records[1]: class_id = 1 disagrees with type_id = 1"), std::string::npos)
      << msg;
  bad = v;
  bad[0].box3d.w = -1.0;
  msg = message_of([&] { (void)to_text(bad); });
  EXPECT_NE(msg.find("records[0]: 3D box size w = -1 is negative"), std::string::npos) << msg;
}

TEST(KittiObjects, ToKittiObjectMatchesAb3dmotResultLine) {
  const auto d = moth::io::parse_kitti_detections(kDetectionLine)[0];
  const KittiObject o = moth::io::to_kitti_object(d, 1);
  EXPECT_EQ(to_text(std::vector<KittiObject>{o}), std::string(kResultLine) + "\n");
  KittiDetection bad = d;
  bad.type_id = 9;
  EXPECT_THROW((void)moth::io::to_kitti_object(bad, 1), moth::InvalidArgument);
  EXPECT_THROW((void)moth::io::to_kitti_object(d, -1), moth::InvalidArgument);
}

TEST(KittiGrouping, GroupByFrameMatchesBruteForce) {
  std::mt19937 rng(21);
  std::vector<KittiObject> v;
  for (int i = 0; i < 400; ++i) {
    KittiObject o = random_object(rng, 2);
    o.frame = std::uniform_int_distribution<int>(0, 40)(rng);
    o.track_id = i;  // unique, to check the order within a frame
    v.push_back(o);
  }
  int max_frame = 0;
  for (const auto& o : v) max_frame = std::max(max_frame, o.frame);
  const auto groups = moth::io::group_by_frame(v);
  ASSERT_EQ(groups.size(), static_cast<std::size_t>(max_frame + 1));
  for (int f = 0; f <= max_frame; ++f) {
    std::vector<KittiObject> expected;
    for (const auto& o : v) {
      if (o.frame == f) expected.push_back(o);
    }
    EXPECT_EQ(groups[static_cast<std::size_t>(f)], expected) << "frame " << f;
  }
  EXPECT_EQ(moth::io::group_by_frame(v, 60).size(), 60u);
  EXPECT_TRUE(moth::io::group_by_frame(std::vector<KittiObject>{}).empty());
  const std::string msg = message_of([&] { (void)moth::io::group_by_frame(v, max_frame); });
  EXPECT_NE(msg.find("is out of range; allowed [0, " + std::to_string(max_frame - 1) + "]"),
            std::string::npos)
      << msg;
  std::vector<KittiDetection> dets{random_detection(rng, 4), random_detection(rng, 4)};
  dets[0].frame = 3;
  dets[1].frame = 1;
  const auto dg = moth::io::group_by_frame(dets);
  ASSERT_EQ(dg.size(), 4u);
  EXPECT_EQ(dg[3], std::vector<KittiDetection>{dets[0]});
  EXPECT_EQ(dg[1], std::vector<KittiDetection>{dets[1]});
}

TEST(KittiMerge, MergeIsAStableSortByFrameOfTheConcatenation) {
  std::mt19937 rng(33);
  std::array<std::vector<KittiObject>, 3> parts;
  const std::array<const char*, 3> types{"Car", "Pedestrian", "Cyclist"};
  int id = 0;
  for (std::size_t c = 0; c < 3; ++c) {
    for (int i = 0; i < 150; ++i) {
      KittiObject o = random_object(rng, 6);
      o.type = types[c];
      o.class_id = moth::io::kitti_class_from_type(o.type);
      o.box3d = KittiBox3{1.5, 1.6, 4.0, 1, 2, 10, 0.1};
      o.frame = std::uniform_int_distribution<int>(0, 30)(rng);  // unsorted input too
      o.track_id = id++;
      parts[c].push_back(o);
    }
  }
  const auto merged = moth::io::merge_ab3dmot_classes(parts[0], parts[1], parts[2]);
  std::vector<KittiObject> expected;
  for (int f = 0; f <= 30; ++f) {
    for (const auto& part : parts) {
      for (const auto& o : part) {
        if (o.frame == f) expected.push_back(o);
      }
    }
  }
  EXPECT_EQ(merged, expected);
  EXPECT_EQ(moth::io::merge_by_frame(parts), expected);
}

TEST(Seqmap, ParsesWritesAndToleratesWhitespace) {
  const std::string text = "0000 empty 000000 000154\n0002 empty 000000 000233\n";
  const auto v = moth::io::parse_seqmap(text);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], (moth::io::SeqmapEntry{"0000", 0, 154}));
  EXPECT_EQ(v[1].num_frames(), 233);
  std::ostringstream os;
  moth::io::write_seqmap(os, v);
  EXPECT_EQ(os.str(), text);
  EXPECT_EQ(moth::io::parse_seqmap("\r\n 0000\tempty 0 154 \r\n\n0002 x 000000 233"), v);
  EXPECT_TRUE(moth::io::parse_seqmap("").empty());
  const std::vector<moth::io::SeqmapEntry> odd{{"seq_a", 5, 1234567}, {"b", 0, 0}};
  const auto path = temp_path("seqmap.txt");
  moth::io::write_seqmap(path, odd);
  EXPECT_EQ(moth::io::read_seqmap(path), odd);
}

TEST(Seqmap, EveryMalformedLineNamesFileLineAndReason) {
  const std::vector<BadLine> cases{
      {"0003 empty 000000", "expected 4 fields (name empty start end+1), found 3"},
      {"0003 empty 000000 000144 x", "found 5"},
      {"0003 empty a 000144", "field 3 (start) = 'a' is not an integer"},
      {"0003 empty 0 1.5", "field 4 (end+1) = '1.5' is not an integer"},
      {"0003 empty -1 000144", "start = -1 is negative; allowed >= 0"},
      {"0003 empty 000010 000009", "end+1 = 9 is before start = 10"},
      {"0000 empty 000000 000010", "sequence '0000' is listed again (first at line 1)"},
  };
  const auto path = temp_path("bad_seqmap.txt");
  for (const BadLine& c : cases) {
    write_file(path, "0000 empty 000000 000154\r\n\n" + c.line + "\n");
    const std::string msg = message_of([&] { (void)moth::io::read_seqmap(path); });
    EXPECT_NE(msg.find(path.string() + ":3: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.reason), std::string::npos) << "expected '" << c.reason << "' in: " << msg;
  }
  std::ostringstream os;
  std::string msg = message_of(
      [&] { moth::io::write_seqmap(os, std::vector<moth::io::SeqmapEntry>{{"a", 3, 2}}); });
  EXPECT_NE(msg.find("write_seqmap: entries[0]: frames [3, 2) are invalid"), std::string::npos)
      << msg;
  msg = message_of([&] {
    moth::io::write_seqmap(os, std::vector<moth::io::SeqmapEntry>{{"a", 0, 2}, {"a", 0, 3}});
  });
  EXPECT_NE(msg.find("entries[1]: name 'a' repeats entries[0]"), std::string::npos) << msg;
  msg = message_of(
      [&] { moth::io::write_seqmap(os, std::vector<moth::io::SeqmapEntry>{{"", 0, 2}}); });
  EXPECT_NE(msg.find("name '' is not a single non-empty token"), std::string::npos) << msg;
}

}  // namespace
