#include "drivers/pcd/pcd_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/datasets.h"
#include "worldmodel/pose.h"

namespace pickplace::drivers {
namespace {

namespace fs = std::filesystem;
using worldmodel::PointCloud;

class PcdIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pcd_io_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

PointCloud OrganizedCloud() {
  PointCloud c;
  c.width = 4;
  c.height = 3;
  const float nan = std::nanf("");
  for (int i = 0; i < 12; ++i) {
    if (i == 5) {
      c.points.emplace_back(nan, nan, nan);
    } else {
      c.points.emplace_back(0.1f * i, -0.37f * i + 0.001f, 1.0f + 0.123456f * i);
    }
    c.colours.push_back({static_cast<std::uint8_t>(20 * i), static_cast<std::uint8_t>(255 - i),
                         static_cast<std::uint8_t>(i)});
  }
  c.X_base_sensor = worldmodel::MakePose(0.07, 0.06, 1.2, -2.1, 0.02, -1.6);
  return c;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b, float tolerance) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.points[i].allFinite()) {
      EXPECT_FALSE(b.points[i].allFinite()) << i;
      continue;
    }
    EXPECT_LE((a.points[i] - b.points[i]).cwiseAbs().maxCoeff(), tolerance) << i;
  }
  ASSERT_EQ(a.colours.size(), b.colours.size());
  for (std::size_t i = 0; i < a.colours.size(); ++i) EXPECT_TRUE(a.colours[i] == b.colours[i]) << i;
  EXPECT_TRUE(a.X_base_sensor.translation().isApprox(b.X_base_sensor.translation(), 1e-6));
  EXPECT_TRUE(a.X_base_sensor.linear().isApprox(b.X_base_sensor.linear(), 1e-6));
}

TEST_F(PcdIoTest, RoundTripsOrganizedColouredCloudsInEveryEncoding) {
  const PointCloud c = OrganizedCloud();
  for (auto [encoding, tolerance] :
       {std::pair{PcdEncoding::kBinaryCompressed, 0.0f}, std::pair{PcdEncoding::kBinary, 0.0f},
        std::pair{PcdEncoding::kAscii, 1e-6f}}) {
    const std::string path = Path("c.pcd");
    WritePcd(c, path, encoding);
    const PcdContents back = ReadPcd(path);
    ExpectSameCloud(c, back.cloud, tolerance);
    EXPECT_TRUE(back.labels.empty());
  }
}

TEST_F(PcdIoTest, RoundTripsLabels) {
  PointCloud c = OrganizedCloud();
  c.colours.clear();
  std::vector<std::uint32_t> labels;
  for (std::uint32_t i = 0; i < c.size(); ++i) labels.push_back(i % 3 + 1);
  WriteLabelledPcd(c, labels, Path("l.pcd"));
  const PcdContents back = ReadPcd(Path("l.pcd"));
  ExpectSameCloud(c, back.cloud, 0.0f);
  EXPECT_EQ(back.labels, labels);
  EXPECT_THROW(WriteLabelledPcd(c, {1, 2}, Path("bad.pcd")), std::invalid_argument);
}

TEST_F(PcdIoTest, ViewpointIsTheSensorPoseInBase) {
  const PointCloud c = OrganizedCloud();
  WritePcd(c, Path("v.pcd"), PcdEncoding::kAscii);
  std::ifstream in(Path("v.pcd"));
  std::string line;
  bool found = false;
  while (std::getline(in, line)) {
    if (line.rfind("VIEWPOINT", 0) == 0) {
      std::istringstream s(line.substr(9));
      double tx, ty, tz, qw, qx, qy, qz;
      s >> tx >> ty >> tz >> qw >> qx >> qy >> qz;
      EXPECT_NEAR(tx, 0.07, 1e-6);
      EXPECT_NEAR(ty, 0.06, 1e-6);
      EXPECT_NEAR(tz, 1.2, 1e-6);
      const Eigen::Quaterniond q(c.X_base_sensor.linear());
      EXPECT_NEAR(std::abs(qw * q.w() + qx * q.x() + qy * q.y() + qz * q.z()), 1.0, 1e-6);
      found = true;
    }
  }
  EXPECT_TRUE(found);
}

TEST_F(PcdIoTest, BadFilesGiveErrorsNamingTheFile) {
  try {
    ReadPcd(Path("missing.pcd"));
    FAIL() << "no error for a missing file";
  } catch (const PcdError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.pcd"), std::string::npos);
  }
  EXPECT_THROW(ReadPcd(dir_.string()), PcdError);
  std::ofstream(Path("garbage.pcd")) << "this is not a point cloud\n";
  EXPECT_THROW(ReadPcd(Path("garbage.pcd")), PcdError);
  std::ofstream(Path("noxyz.pcd")) << "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\n"
                                      "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                      "POINTS 1\nDATA ascii\n1 2 3\n";
  try {
    ReadPcd(Path("noxyz.pcd"));
    FAIL() << "no error for a cloud without x y z";
  } catch (const PcdError& e) {
    EXPECT_NE(std::string(e.what()).find("x, y, z"), std::string::npos);
  }
  std::ofstream(Path("badview.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                        "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 3 0 0 0\n"
                                        "POINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_THROW(ReadPcd(Path("badview.pcd")), PcdError);
}

TEST_F(PcdIoTest, TruncatedBinaryDataIsRejected) {
  const PointCloud c = OrganizedCloud();
  for (auto encoding : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    WritePcd(c, Path("t.pcd"), encoding);
    // Cut the file in the middle of its point data (PCL pads binary files with zeros to a page,
    // so cutting a few bytes off the end would only remove padding).
    std::ifstream in(Path("t.pcd"), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::size_t body = bytes.find('\n', bytes.find("\nDATA ") + 1) + 1;
    ASSERT_NE(body, std::string::npos);
    fs::resize_file(Path("t.pcd"), body + 10);
    EXPECT_THROW(ReadPcd(Path("t.pcd")), PcdError) << static_cast<int>(encoding);
  }
}

// Inputs the PCD fuzz target (fuzz/pcd_fuzz.cc) runs on; before the pre-check knew them, each one
// crashed the reader (sanitizer report or out of memory) or was read as a wrong cloud.
TEST_F(PcdIoTest, FuzzFindingsGiveClearErrors) {
  const auto header = [](const std::string& width, const std::string& height,
                         const std::string& points, const std::string& data) {
    return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + width +
           "\nHEIGHT " + height + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data +
           "\n";
  };
  const auto expect_error = [&](const std::string& name, const std::string& bytes,
                                const std::string& message) {
    std::ofstream(Path(name), std::ios::binary) << bytes;
    try {
      ReadPcd(Path(name));
      ADD_FAILURE() << name << ": no error";
    } catch (const PcdError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  // WIDTH x HEIGHT overflowed a signed 64-bit product (UBSan).
  expect_error("overflow.pcd", header("4294967296", "4294967296", "0", "binary"),
               "WIDTH must be an integer from 0 to 4294967295");
  // PCL allocated WIDTH x 12 bytes (48 GB) for an ASCII file of one line.
  expect_error("ascii_huge.pcd", header("4294967295", "1", "4294967295", "ascii") + "1 2 3\n",
               "truncated: the header promises more points");
  // A 16-byte LZF block claiming 1.2 GB: PCL allocated all of it before decompressing.
  const std::uint32_t block[2] = {16, 1200000000};
  expect_error("bomb.pcd",
               header("100000000", "1", "100000000", "binary_compressed") +
                   std::string(reinterpret_cast<const char*>(block), 8) + std::string(16, '\x01'),
               "the compressed block is too small for the data it claims to hold");
  // PCL read a short ASCII line, a blank one or a word as a point at the origin, silently.
  expect_error("short_line.pcd", header("2", "1", "2", "ascii") + "1 2 3\n4 5\n",
               "point line 2 has 2 values, not 3");
  expect_error("blank_line.pcd", header("2", "1", "2", "ascii") + "1 2 3\n \n4 5 6\n",
               "point line 2 has 0 values, not 3");
  expect_error("word.pcd", header("2", "1", "2", "ascii") + "1 2 3\n4 five 6\n",
               "point line 2: 'five' is not a number");
  expect_error("control.pcd", header("2", "1\v", "2", "ascii") + "1 2 3\n4 5 6\n",
               "has a control character");

  // Found by the fuzzer: binary data whose first bytes spell "DATA". PCL reads on after the DATA
  // line and threw std::out_of_range on this second, valueless DATA "line".
  expect_error("data_twice.pcd", header("3", "1", "3", "binary") + "DATA" + std::string(32, '\0'),
               "the point data starts with 'DATA', which PCL would read as a header line");

  // The checks keep what PCL reads well: CRLF line ends, tabs, empty lines between points.
  std::ofstream(Path("crlf.pcd"), std::ios::binary)
      << "VERSION 0.7\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\nCOUNT 1 1 1\r\n"
         "WIDTH 2\r\nHEIGHT 1\r\nVIEWPOINT 0 0 0 1 0 0 0\r\nPOINTS 2\r\nDATA ascii\r\n"
         "1 2 3\r\n\n4\t5  6";
  const PcdContents c = ReadPcd(Path("crlf.pcd"));
  ASSERT_EQ(c.cloud.size(), 2u);
  EXPECT_EQ(c.cloud.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.cloud.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST_F(PcdIoTest, WritingIntoAMissingFolderFails) {
  EXPECT_THROW(WritePcd(OrganizedCloud(), Path("no/such/folder/c.pcd")), PcdError);
}

TEST(PcdIoSharedDataTest, ReadsTheMosdAndPclTutorialClouds) {
  const std::string mosd = pickplace::testing::ShippedCloud("learn30.pcd");
  const PcdContents m = ReadPcd(mosd);
  EXPECT_EQ(m.cloud.width, 640u);
  EXPECT_EQ(m.cloud.height, 480u);
  ASSERT_EQ(m.labels.size(), 307200u);
  EXPECT_TRUE(m.cloud.has_colours());
  std::size_t labelled_table = 0;
  for (auto l : m.labels) labelled_table += (l >= 1 && l <= 9) ? 1 : 0;
  EXPECT_GT(labelled_table, 10000u);

  const std::string mug = pickplace::testing::ShippedCloud("table_scene_mug_stereo_textured.pcd");
  const PcdContents t = ReadPcd(mug);
  EXPECT_EQ(t.cloud.size(), 307200u);
  EXPECT_EQ(t.cloud.CountFinite(), 209280u);
}

}  // namespace
}  // namespace pickplace::drivers
