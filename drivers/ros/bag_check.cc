#include "drivers/ros/bag_check.h"

#include <bzlib.h>

#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include <roslz4/lz4s.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include "drivers/ros/bag_recording.h"

namespace pickplace::drivers::ros1 {
namespace {

// Record ops and versions of rosbag format 2.0 (rosbag/constants.h).
constexpr std::uint8_t kOpMsgDef = 0x01;
constexpr std::uint8_t kOpMsgData = 0x02;
constexpr std::uint8_t kOpFileHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr std::uint64_t kVersionLineBytes = 13;  // "#ROSBAG V2.0\n", checked by ReadBag
constexpr std::uint32_t kNsecPerSec = 1000000000u;

using Fields = std::map<std::string, std::string>;

std::uint32_t LoadU32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Parses a record header (a run of <u32 length><name=value> fields) as ros::Header::parse does,
// but checking every length against the bytes present. Returns false on a malformed header.
bool ParseFields(const char* p, std::uint64_t n, Fields* out) {
  std::uint64_t i = 0;
  while (i < n) {
    if (n - i < 4) return false;
    const std::uint32_t len = LoadU32(p + i);
    i += 4;
    if (len > n - i) return false;
    const std::string field(p + i, len);
    i += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) return false;
    (*out)[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return true;
}

// The message types ReadBag deserializes, by md5 (rosbag's MessageInstance::isType test).
enum class MsgType { kOther, kPointCloud2, kLaserScan, kJointState, kTfMessage };

MsgType TypeOf(const std::string& md5) {
  namespace mt = ::ros::message_traits;
  if (md5 == mt::MD5Sum<sensor_msgs::PointCloud2>::value()) return MsgType::kPointCloud2;
  if (md5 == mt::MD5Sum<sensor_msgs::LaserScan>::value()) return MsgType::kLaserScan;
  if (md5 == mt::MD5Sum<sensor_msgs::JointState>::value()) return MsgType::kJointState;
  if (md5 == mt::MD5Sum<tf2_msgs::TFMessage>::value()) return MsgType::kTfMessage;
  return MsgType::kOther;
}

// Walks a serialized message as ros::serialization would read it, checking that every length
// prefix fits in what is left (ROS resizes a vector to its length before checking) and that every
// std_msgs/Header stamp is a normalised time (ros::Time throws on others).
class MessageWalker {
 public:
  MessageWalker(const char* p, std::uint64_t n) : p_(p), n_(n) {}

  /// Empty when the message is well formed, else what is wrong.
  std::string Check(MsgType type) {
    switch (type) {
      case MsgType::kPointCloud2:
        Header();
        Skip(8);  // height, width
        for (std::uint32_t i = 0, count = U32(); ok() && i < count; ++i) {
          String();
          Skip(9);  // offset, datatype, count
        }
        Skip(9);  // is_bigendian, point_step, row_step
        Array(1);
        Skip(1);  // is_dense
        break;
      case MsgType::kLaserScan:
        Header();
        Skip(28);  // angles, times, range limits
        Array(4);
        Array(4);
        break;
      case MsgType::kJointState:
        Header();
        for (std::uint32_t i = 0, count = U32(); ok() && i < count; ++i) String();
        Array(8);
        Array(8);
        Array(8);
        break;
      case MsgType::kTfMessage:
        for (std::uint32_t i = 0, count = U32(); ok() && i < count; ++i) {
          Header();
          String();
          Skip(56);  // translation and rotation, 7 doubles
        }
        break;
      case MsgType::kOther:
        break;
    }
    return error_;
  }

 private:
  bool ok() const { return error_.empty(); }
  void Fail(const std::string& what) {
    if (ok()) error_ = what + " at message byte " + std::to_string(i_);
  }
  void Skip(std::uint64_t k) {
    if (!ok()) return;
    if (k > n_ - i_) return Fail("message is shorter than its fields");
    i_ += k;
  }
  std::uint32_t U32() {
    if (!ok() || n_ - i_ < 4) {
      Fail("message is shorter than its fields");
      return 0;
    }
    const std::uint32_t v = LoadU32(p_ + i_);
    i_ += 4;
    return v;
  }
  void Array(std::uint64_t element_bytes) {
    const std::uint32_t count = U32();
    if (!ok()) return;
    if (count > (n_ - i_) / element_bytes) {
      return Fail("array of " + std::to_string(count) + " elements longer than the message");
    }
    i_ += count * element_bytes;
  }
  void String() { Array(1); }
  void Header() {
    Skip(8);  // seq, stamp.sec
    if (U32() >= kNsecPerSec && ok()) Fail("header stamp has 1e9 or more nanoseconds");
    String();
  }

  const char* p_;
  std::uint64_t n_;
  std::uint64_t i_ = 0;
  std::string error_;
};

struct Connection {
  std::string topic;
  MsgType type = MsgType::kOther;
};

struct IndexEntry {
  std::uint32_t offset;
  std::uint32_t connection;
};

class BagChecker {
 public:
  explicit BagChecker(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw BagError(path + ": cannot open");
    in_.seekg(0, std::ios::end);
    file_size_ = static_cast<std::uint64_t>(in_.tellg());
  }

  void Run() {
    const Record header = ReadRecord(kVersionLineBytes, "the file header record");
    RequireOp(header, kOpFileHeader);
    if (header.fields.count("encryptor")) {
      Fail(kVersionLineBytes, "the bag is encrypted, which this reader does not support");
    }
    const std::uint64_t index_pos = U64(header, "index_pos");
    if (index_pos == 0) {
      Fail(kVersionLineBytes,
           "the bag has no index (its recorder did not close it; 'rosbag reindex' may recover it)");
    }
    if (index_pos >= file_size_) {
      Fail(kVersionLineBytes, "the index position " + std::to_string(index_pos) +
                                  " lies past the end of the file (truncated, or not closed by "
                                  "its recorder: 'rosbag reindex' may recover it)");
    }
    if (index_pos < header.end) {
      Fail(kVersionLineBytes,
           "the index position " + std::to_string(index_pos) + " lies inside the file header");
    }
    const std::uint32_t connection_count = U32(header, "conn_count");
    const std::uint32_t chunk_count = U32(header, "chunk_count");

    std::uint64_t pos = index_pos;
    for (std::uint32_t i = 0; i < connection_count; ++i) pos = ReadConnection(pos);

    struct ChunkInfo {
      std::uint64_t pos;
      std::size_t connections;
    };
    std::vector<ChunkInfo> chunks;
    for (std::uint32_t i = 0; i < chunk_count; ++i) {
      const Record info = ReadRecord(pos, "a chunk info record");
      RequireOp(info, kOpChunkInfo);
      if (U32(info, "ver") != 1) Fail(pos, "chunk info record of an unknown version");
      U64(info, "start_time");
      U64(info, "end_time");
      const std::uint64_t count = U32(info, "count");
      if (info.data_len != count * 8)
        Fail(pos, "chunk info record's size does not match its count");
      const std::string data = ReadBytes(info.data_pos, info.data_len, "chunk info");
      std::set<std::uint32_t> ids;
      for (std::uint64_t k = 0; k < count; ++k) ids.insert(LoadU32(data.data() + 8 * k));
      chunks.push_back({U64(info, "chunk_pos"), ids.size()});
      pos = info.end;
    }
    // Several chunk infos may name one chunk: rosbag then reads its index twice; check it once.
    std::set<std::uint64_t> checked;
    for (const ChunkInfo& chunk : chunks) {
      if (checked.insert(chunk.pos).second) CheckChunk(chunk.pos, chunk.connections);
    }
  }

 private:
  struct Record {
    Fields fields;
    std::uint64_t pos = 0;       // where the record starts
    std::uint64_t data_pos = 0;  // its data, after the header and the data length
    std::uint32_t data_len = 0;
    std::uint64_t end = 0;  // the next record
  };

  [[noreturn]] void Fail(std::uint64_t offset, const std::string& what) const {
    throw BagError(path_ + ": not a readable rosbag: " + what + " (at byte " +
                   std::to_string(offset) + "); the file is corrupt or truncated");
  }

  std::string ReadBytes(std::uint64_t pos, std::uint64_t n, const char* what) {
    if (pos > file_size_ || n > file_size_ - pos) {
      Fail(pos, std::string(what) + " runs past the end of the file");
    }
    std::string out(n, '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(out.data(), static_cast<std::streamsize>(n));
    if (!in_) Fail(pos, std::string("cannot read ") + what);
    return out;
  }

  // <u32 header length><header><u32 data length><data>, all within the file.
  Record ReadRecord(std::uint64_t pos, const char* what) {
    Record r;
    r.pos = pos;
    const std::uint32_t header_len = LoadU32(ReadBytes(pos, 4, what).data());
    if (file_size_ - pos - 4 < std::uint64_t{header_len} + 4) {
      Fail(pos, std::string(what) + " runs past the end of the file");
    }
    const std::string header = ReadBytes(pos + 4, header_len, what);
    if (!ParseFields(header.data(), header.size(), &r.fields)) {
      Fail(pos, std::string(what) + " has a malformed header");
    }
    r.data_len = LoadU32(ReadBytes(pos + 4 + header_len, 4, what).data());
    r.data_pos = pos + 8 + header_len;
    if (r.data_len > file_size_ - r.data_pos) {
      Fail(pos, std::string(what) + " runs past the end of the file");
    }
    r.end = r.data_pos + r.data_len;
    return r;
  }

  const std::string& Field(const Record& r, const std::string& name, std::size_t size) const {
    const auto it = r.fields.find(name);
    if (it == r.fields.end()) Fail(r.pos, "record without its '" + name + "' field");
    if (size > 0 && it->second.size() != size) {
      Fail(r.pos, "record field '" + name + "' has " + std::to_string(it->second.size()) +
                      " bytes, not " + std::to_string(size));
    }
    if (it->second.empty()) Fail(r.pos, "record field '" + name + "' is empty");
    return it->second;
  }
  std::uint32_t U32(const Record& r, const std::string& name) const {
    return LoadU32(Field(r, name, 4).data());
  }
  std::uint64_t U64(const Record& r, const std::string& name) const {
    std::uint64_t v;
    std::memcpy(&v, Field(r, name, 8).data(), 8);
    return v;
  }
  void RequireOp(const Record& r, std::uint8_t op) const {
    const auto actual = static_cast<std::uint8_t>(Field(r, "op", 1)[0]);
    if (actual != op) {
      Fail(r.pos, "expected a record of op " + std::to_string(op) + ", found op " +
                      std::to_string(actual));
    }
  }

  // A connection record: its header, then the connection header (type, md5sum, ...) as data.
  std::uint64_t ReadConnection(std::uint64_t pos) {
    const Record r = ReadRecord(pos, "a connection record");
    RequireOp(r, kOpConnection);
    const std::uint32_t id = U32(r, "conn");
    Connection c;
    c.topic = Field(r, "topic", 0);
    const std::string data = ReadBytes(r.data_pos, r.data_len, "a connection header");
    Fields header;
    if (!ParseFields(data.data(), data.size(), &header)) {
      Fail(pos, "connection record has a malformed connection header");
    }
    c.type = TypeOf(header["md5sum"]);
    connections_.emplace(id, c);  // rosbag keeps the first record of an id
    return r.end;
  }

  // A chunk, the index records after it, and every message they index.
  void CheckChunk(std::uint64_t pos, std::size_t index_records) {
    const Record chunk = ReadRecord(pos, "a chunk");
    RequireOp(chunk, kOpChunk);
    const std::string compression = Field(chunk, "compression", 0);
    const std::uint32_t size = U32(chunk, "size");
    if (compression != "none" && compression != "bz2" && compression != "lz4") {
      Fail(pos, "chunk compression '" + compression + "' (none, bz2 or lz4 expected)");
    }
    std::vector<IndexEntry> entries;
    std::uint64_t index_pos = chunk.end;
    for (std::size_t i = 0; i < index_records; ++i) {
      const Record index = ReadRecord(index_pos, "an index record");
      RequireOp(index, kOpIndexData);
      if (U32(index, "ver") != 1) Fail(index_pos, "index record of an unknown version");
      const std::uint32_t connection = U32(index, "conn");
      if (!connections_.count(connection)) {
        Fail(index_pos, "index record of connection " + std::to_string(connection) +
                            ", which the bag does not declare");
      }
      const std::uint64_t count = U32(index, "count");
      if (index.data_len != count * 12) {
        Fail(index_pos, "index record's size does not match its count");
      }
      const std::string data = ReadBytes(index.data_pos, index.data_len, "an index record");
      for (std::uint64_t k = 0; k < count; ++k) {
        if (LoadU32(data.data() + 12 * k + 4) >= kNsecPerSec) {
          Fail(index_pos, "index entry time has 1e9 or more nanoseconds");
        }
        entries.push_back({LoadU32(data.data() + 12 * k + 8), connection});
      }
      index_pos = index.end;
    }
    if (entries.empty()) return;

    // The chunk as rosbag will hold it in memory.
    std::string buffer;
    if (compression == "none") {
      buffer = ReadBytes(chunk.data_pos, chunk.data_len, "a chunk");
    } else {
      if (size > kMaxBagChunkBytes) {
        Fail(pos, "chunk of " + std::to_string(size) + " bytes uncompressed (at most " +
                      std::to_string(kMaxBagChunkBytes) + " accepted)");
      }
      std::string packed = ReadBytes(chunk.data_pos, chunk.data_len, "a chunk");
      buffer.assign(size, '\0');
      unsigned int produced = size;
      const bool ok = compression == "bz2"
                          ? BZ2_bzBuffToBuffDecompress(buffer.data(), &produced, packed.data(),
                                                       chunk.data_len, 0, 0) == BZ_OK
                          : roslz4_buffToBuffDecompress(packed.data(), chunk.data_len,
                                                        buffer.data(), &produced) >= 0;
      if (!ok) Fail(pos, compression + " chunk does not decompress");
      if (produced != size) Fail(pos, "chunk decompresses to another size than it states");
    }
    std::set<std::pair<std::uint32_t, std::uint32_t>> checked;  // (offset, connection)
    for (const IndexEntry& e : entries) {
      if (checked.insert({e.offset, e.connection}).second) CheckMessage(buffer, pos, e);
    }
  }

  // What rosbag's readMessageDataHeaderFromBuffer and instantiateBuffer read at an index offset:
  // records (skipping connection and definition records) up to a message record, then its data.
  void CheckMessage(const std::string& chunk, std::uint64_t chunk_pos, const IndexEntry& e) {
    const std::uint64_t n = chunk.size();
    std::uint64_t off = e.offset;
    const auto bad = [&](const std::string& what) {
      Fail(chunk_pos, "chunk holds a " + what + " at chunk byte " + std::to_string(off));
    };
    Fields fields;
    std::uint32_t data_size = 0;
    std::uint8_t op = 0;
    do {
      if (off > n || n - off < 4) bad("record past its end");
      const std::uint32_t header_len = LoadU32(chunk.data() + off);
      if (header_len > n - off - 4 || n - off - 4 - header_len < 4) bad("record past its end");
      fields.clear();
      if (!ParseFields(chunk.data() + off + 4, header_len, &fields)) bad("malformed record header");
      const auto it = fields.find("op");
      if (it == fields.end() || it->second.size() != 1) bad("record without an op");
      op = static_cast<std::uint8_t>(it->second[0]);
      data_size = LoadU32(chunk.data() + off + 4 + header_len);
      off += 8 + std::uint64_t{header_len};
    } while (op == kOpMsgDef || op == kOpConnection);
    if (op != kOpMsgData) bad("index entry that does not point at a message");
    const auto conn = fields.find("conn");
    if (conn == fields.end() || conn->second.size() != 4 ||
        !connections_.count(LoadU32(conn->second.data()))) {
      bad("message of an undeclared connection");
    }
    if (data_size > n - off) bad("message longer than its chunk");
    const std::string error =
        MessageWalker(chunk.data() + off, data_size).Check(connections_.at(e.connection).type);
    if (!error.empty())
      bad("malformed message on " + connections_.at(e.connection).topic + " (" + error + ")");
  }

  std::string path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  std::map<std::uint32_t, Connection> connections_;
};

}  // namespace

void CheckBagStructure(const std::string& path) { BagChecker(path).Run(); }

}  // namespace pickplace::drivers::ros1
