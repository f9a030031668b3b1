// Ray-map files: round trip and every malformed-file error naming file and line.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "moth/io/ray_map.hpp"

namespace {

namespace fs = std::filesystem;
using moth::RayMapCamera;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A unique temporary file, removed with the object.
class TempFile {
 public:
  TempFile() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("moth_ray_map_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             std::to_string(counter++) + "_" + std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".txt");
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  void write(const std::string& text) const {
    std::ofstream(path_, std::ios::binary) << text;
  }

 private:
  fs::path path_;
};

RayMapCamera sample_camera() {
  std::vector<Eigen::Vector2f> t;
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) t.emplace_back((float(u) - 3.0f) / 4.7f + 1e-7f * float(v), (float(v) - 2.0f) / 4.3f);
  t[8] = Eigen::Vector2f(kNaN, kNaN);
  return RayMapCamera(7, 5, t);
}

TEST(RayMapFile, RoundTripIsExact) {
  const TempFile file;
  const RayMapCamera cam = sample_camera();
  moth::io::write_ray_map(file.path(), cam);
  const RayMapCamera back = moth::io::read_ray_map(file.path());
  ASSERT_EQ(back.width(), 7);
  ASSERT_EQ(back.height(), 5);
  for (std::size_t i = 0; i < cam.unit_plane().size(); ++i) {
    const Eigen::Vector2f a = cam.unit_plane()[i], b = back.unit_plane()[i];
    if (std::isnan(a.x())) {
      EXPECT_TRUE(std::isnan(b.x()) && std::isnan(b.y())) << i;
    } else {
      EXPECT_EQ(a, b) << i;  // bit-exact floats
    }
  }
  EXPECT_EQ(back.ray(1, 1), Eigen::Vector3f::Zero());
  std::ifstream in(file.path());
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "moth-ray-map 1 7 5");
}

TEST(RayMapFile, AcceptsCrlfAndTrailingBlankLines) {
  const TempFile file;
  std::string text = "moth-ray-map 1 2 2\r\n0 0\r\n+0.5 0\r\n0 0.5\r\nnan nan\r\n\r\n\n";
  file.write(text);
  const RayMapCamera cam = moth::io::read_ray_map(file.path());
  EXPECT_EQ(cam.unit_plane(1, 0), Eigen::Vector2f(0.5f, 0.0f));
  EXPECT_EQ(cam.ray(1, 1), Eigen::Vector3f::Zero());
}

/// Expects read_ray_map to throw with "<file>:<line>:" and `reason` in the message.
void expect_error(const std::string& text, int line, const std::string& reason) {
  const TempFile file;
  file.write(text);
  try {
    (void)moth::io::read_ray_map(file.path());
    ADD_FAILURE() << "expected InvalidArgument for:\n" << text;
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.path().string() + ":" + std::to_string(line) + ": "), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << what;
  }
}

TEST(RayMapFile, MalformedFilesNameFileAndLine) {
  expect_error("", 0, "empty file");
  expect_error("moth-rays 1 2 2\n", 1, "not a ray-map file");
  expect_error("moth-ray-map 2 2 2\n", 1, "unsupported ray-map version");
  expect_error("moth-ray-map 1 2\n", 1, "not a ray-map file");
  expect_error("moth-ray-map 1 two 2\n", 1, "non-numeric width");
  expect_error("moth-ray-map 1 1 2\n", 1, "out of range");
  expect_error("moth-ray-map 1 2 2\n0 0\n0 0\n", 3, "truncated: expected 4 entries");
  expect_error("moth-ray-map 1 2 2\n0 0\n0 zero\n0 0\n0 0\n", 3, "non-numeric y 'zero'");
  expect_error("moth-ray-map 1 2 2\n0 0\n0 0 0\n0 0\n0 0\n", 3, "expected 2 values");
  expect_error("moth-ray-map 1 2 2\n0 0\n0 0\n0 0\n0 0\n1 1\n", 6, "extra line");
  expect_error("moth-ray-map 1 2 2\n0 0\nnan 0\n0 0\n0 0\n", 3, "half-NaN");
  expect_error("moth-ray-map 1 2 2\n0 0\ninf 0\n0 0\n0 0\n", 3, "infinite");
  expect_error("moth-ray-map 1 2 2\n0 0\n0.5x 0\n0 0\n0 0\n", 3, "non-numeric x");
}

TEST(RayMapFile, MissingFileIsNamed) {
  try {
    (void)moth::io::read_ray_map("/nonexistent/dir/map.txt");
    FAIL();
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/map.txt"), std::string::npos);
  }
  EXPECT_THROW(moth::io::write_ray_map("/nonexistent/dir/map.txt", sample_camera()), moth::InvalidArgument);
}

}  // namespace
