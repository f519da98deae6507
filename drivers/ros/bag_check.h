#pragma once

// The structural check ReadBag runs before rosbag_storage opens a bag. No ROS types here.

#include <cstdint>
#include <string>

namespace pickplace::drivers::ros1 {

/// Largest chunk (uncompressed) the check accepts: rosbag allocates a chunk's size as the file
/// states it; recorders write chunks of 768 KiB, or one message when it is larger.
inline constexpr std::uint64_t kMaxBagChunkBytes = std::uint64_t{256} << 20;

/// Checks a rosbag of format 2.0 before rosbag_storage reads it. rosbag trusts every length and
/// offset in the file: a corrupt bag makes it allocate gigabytes, read outside its buffers, or
/// load an encryption plugin named in the file. So every record ReadBag makes rosbag read is
/// checked to lie within the file: the file header, the connection and chunk-info records, each
/// chunk and its index records, and every indexed message (chunks are decompressed for this, as
/// rosbag will); messages of the types ReadBag deserializes (PointCloud2, LaserScan, JointState,
/// TFMessage) also have every array length checked against the bytes present, and their stamps
/// checked to be valid ROS times. Throws BagError (bag_recording.h) naming the file, what is
/// wrong and the byte offset: "not a readable rosbag: ... (at byte N)".
void CheckBagStructure(const std::string& path);

}  // namespace pickplace::drivers::ros1
