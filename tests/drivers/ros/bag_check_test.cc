#include "drivers/ros/bag_check.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "drivers/ros/bag_recording.h"

namespace pickplace::drivers::ros1 {
namespace {

namespace fs = std::filesystem;

// A small simulated bag (the bag fuzzer's seed: 2 x 3 stereo points, a laser cloud, tf).
const std::string kSeedBag =
    std::string(PICKPLACE_DATASETS_DIR) + "/../fuzz/corpus/bag/sim_cloud.bag";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::uint32_t U32At(const std::string& bytes, std::size_t pos) {
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + pos, 4);
  return v;
}

void PutU32(std::string* bytes, std::size_t pos, std::uint32_t v) {
  std::memcpy(bytes->data() + pos, &v, 4);
}

class BagCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("bag_check_test_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    seed_ = ReadFile(kSeedBag);
    ASSERT_GT(seed_.size(), 4096u) << kSeedBag;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  // Where the file header's index_pos says the connection records start (found by hand: the
  // field is "index_pos=" followed by 8 little-endian bytes).
  std::size_t IndexPos() const {
    const std::size_t field = seed_.find("index_pos=");
    EXPECT_NE(field, std::string::npos);
    std::uint64_t pos;
    std::memcpy(&pos, seed_.data() + field + 10, 8);
    return static_cast<std::size_t>(pos);
  }

  fs::path dir_;
  std::string seed_;
};

TEST_F(BagCheckTest, TheSeedBagPasses) {
  EXPECT_NO_THROW(CheckBagStructure(kSeedBag));
  const BagRecording r = ReadBag(kSeedBag);
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].stereo.width, 3u);
  EXPECT_EQ(r.frames[0].stereo.height, 2u);
}

// Found by fuzz/bag_fuzz.cc: a connection record whose header length reads 2.3 GB. rosbag
// allocated it before reading (libFuzzer: out-of-memory, malloc(2315255808)).
TEST_F(BagCheckTest, FuzzFindingHugeRecordHeaderLength) {
  std::string bytes = seed_;
  const std::size_t pos = IndexPos();
  ASSERT_LT(U32At(bytes, pos), 1000u);  // the first connection record's real header length
  PutU32(&bytes, pos, 0x8A000000u);
  const std::string path = Write("huge_header.bag", bytes);
  try {
    ReadBag(path);
    FAIL() << "no error";
  } catch (const BagError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("connection record runs past the end of the file (at byte " +
                        std::to_string(pos) + ")"),
              std::string::npos)
        << what;
  }
}

// A stereo cloud whose data array claims 2^31 - 1 bytes: ROS's deserializer allocated 2 GB, then
// threw ros::serialization::StreamOverrunException ("Buffer Overrun"), which escaped ReadBag.
TEST_F(BagCheckTest, MessageArrayLongerThanTheMessageIsABagError) {
  // The stereo message: frame_id, then height, width, the fields, is_bigendian, point_step,
  // row_step, and the data length, which must be height x row_step = 2 x 48 here.
  const std::string frame = "narrow_stereo_optical_frame";
  std::string prefix(4, '\0');
  PutU32(&prefix, 0, static_cast<std::uint32_t>(frame.size()));
  std::size_t data_len_pos = std::string::npos;
  for (std::size_t at = seed_.find(prefix + frame); at != std::string::npos;
       at = seed_.find(prefix + frame, at + 1)) {
    std::size_t p = at + 4 + frame.size();
    if (U32At(seed_, p) != 2 || U32At(seed_, p + 4) != 3) continue;  // not 2 x 3: a tf frame
    const std::uint32_t fields = U32At(seed_, p + 8);
    p += 12;
    for (std::uint32_t f = 0; f < fields; ++f) p += 4 + U32At(seed_, p) + 9;
    ASSERT_EQ(U32At(seed_, p + 5), 48u);  // row_step
    data_len_pos = p + 9;
    break;
  }
  ASSERT_NE(data_len_pos, std::string::npos);
  ASSERT_EQ(U32At(seed_, data_len_pos), 96u);
  std::string bytes = seed_;
  PutU32(&bytes, data_len_pos, 0x7fffffffu);
  const std::string path = Write("long_array.bag", bytes);
  try {
    ReadBag(path);
    FAIL() << "no error";
  } catch (const BagError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("malformed message on /narrow_stereo_textured/points2"), std::string::npos)
        << what;
    EXPECT_NE(what.find("array of 2147483647 elements longer than the message"), std::string::npos)
        << what;
  }
}

// A stereo cloud whose x field sits at offset 2^32 - 2: offset + 4 wrapped to 2 in 32 bits, passed
// the point_step check, and the reader segfaulted 4 GB past the cloud's data.
TEST_F(BagCheckTest, FieldOffsetNearTwoToThe32IsABagError) {
  const std::string frame = "narrow_stereo_optical_frame";
  std::string prefix(4, '\0');
  PutU32(&prefix, 0, static_cast<std::uint32_t>(frame.size()));
  std::size_t x_offset_pos = std::string::npos;
  for (std::size_t at = seed_.find(prefix + frame); at != std::string::npos;
       at = seed_.find(prefix + frame, at + 1)) {
    const std::size_t p = at + 4 + frame.size();
    if (U32At(seed_, p) != 2 || U32At(seed_, p + 4) != 3) continue;     // not the 2 x 3 cloud
    ASSERT_EQ(seed_.substr(p + 12, 5), std::string("\x01\0\0\0x", 5));  // first field: "x"
    x_offset_pos = p + 17;
    break;
  }
  ASSERT_NE(x_offset_pos, std::string::npos);
  ASSERT_EQ(U32At(seed_, x_offset_pos), 0u);
  std::string bytes = seed_;
  PutU32(&bytes, x_offset_pos, 0xFFFFFFFEu);
  try {
    ReadBag(Write("field_offset.bag", bytes));
    FAIL() << "no error";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'x' lies outside point_step"), std::string::npos)
        << e.what();
  }
}

// Found by fuzz/bag_fuzz.cc: a laser scan whose beam times lie past 2^32 s (here time_increment
// = 1e30 s). ros::Time threw std::runtime_error ("Time is out of dual 32-bit range") out of
// ReadBag; now the scans are dropped with a note and the stereo frame is still read.
TEST_F(BagCheckTest, FuzzFindingScanTimesPastRosTimeAreDropped) {
  const std::string scans_bag =
      std::string(PICKPLACE_DATASETS_DIR) + "/../fuzz/corpus/bag/sim_scans.bag";
  std::string bytes = ReadFile(scans_bag);
  // Each LaserScan: header (frame laser_tilt_link), then angle_min, angle_max, angle_increment,
  // time_increment, scan_time, range_min, range_max (float32) and the ranges' count.
  const std::string frame = "laser_tilt_link";
  std::string prefix(4, '\0');
  PutU32(&prefix, 0, static_cast<std::uint32_t>(frame.size()));
  int scans = 0;
  for (std::size_t at = bytes.find(prefix + frame); at != std::string::npos;
       at = bytes.find(prefix + frame, at + 1)) {
    const std::size_t p = at + 4 + frame.size();
    if (p + 32 > bytes.size()) continue;
    float angle_increment;
    std::memcpy(&angle_increment, bytes.data() + p + 8, 4);
    const std::uint32_t ranges = U32At(bytes, p + 28);
    if (!(angle_increment > 0.0f && angle_increment < 1.0f) || ranges < 3 || ranges > 40) {
      continue;  // a tf frame name, not a scan
    }
    const float huge = 1e30f;
    std::memcpy(bytes.data() + p + 12, &huge, 4);
    ++scans;
  }
  ASSERT_EQ(scans, 10);  // the seed's 10 scan lines
  const BagRecording r = ReadBag(Write("scan_times.bag", bytes));
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_FALSE(r.frames[0].laser.has_value());
  bool noted = false;
  for (const std::string& note : r.notes) {
    noted = noted || note.find("not a valid ROS time") != std::string::npos;
  }
  EXPECT_TRUE(noted);
}

TEST_F(BagCheckTest, EncryptedAndUnindexedBagsAreNamed) {
  // The file header's index position 0 means "not indexed" (a recorder killed mid-write).
  std::string unindexed = seed_;
  const std::size_t field = unindexed.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  std::memset(unindexed.data() + field + 10, 0, 8);
  EXPECT_THROW(
      {
        try {
          CheckBagStructure(Write("unindexed.bag", unindexed));
        } catch (const BagError& e) {
          EXPECT_NE(std::string(e.what()).find("no index"), std::string::npos) << e.what();
          throw;
        }
      },
      BagError);
  // rosbag would load the encryption plugin the file header names. "conn_count=" becomes
  // "encryptor==", a field of the same length: the header stays well formed.
  std::string encrypted = seed_;
  const std::size_t count = encrypted.find("conn_count=");
  ASSERT_NE(count, std::string::npos);
  encrypted.replace(count, 11, "encryptor==");
  EXPECT_THROW(
      {
        try {
          CheckBagStructure(Write("encrypted.bag", encrypted));
        } catch (const BagError& e) {
          EXPECT_NE(std::string(e.what()).find("encrypted"), std::string::npos) << e.what();
          throw;
        }
      },
      BagError);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
