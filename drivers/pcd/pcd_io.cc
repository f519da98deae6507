#include "drivers/pcd/pcd_io.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>

namespace pickplace::drivers {
namespace {

using worldmodel::PointCloud;
using worldmodel::Rgb;

// Our messages replace PCL's console output, so that a failure reads as one line.
void QuietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

pcl::PCLPointField Field(const std::string& name, std::uint32_t offset, std::uint8_t datatype) {
  pcl::PCLPointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = datatype;
  f.count = 1;
  return f;
}

void Write(const PointCloud& cloud, const std::vector<std::uint32_t>* labels,
           const std::string& path, PcdEncoding encoding) {
  cloud.Validate();
  if (labels && labels->size() != cloud.size()) {
    throw std::invalid_argument("WriteLabelledPcd: " + std::to_string(labels->size()) +
                                " labels for " + std::to_string(cloud.size()) + " points");
  }
  QuietPcl();
  pcl::PCLPointCloud2 msg;
  msg.width = cloud.width;
  msg.height = cloud.height;
  msg.is_dense = cloud.CountFinite() == cloud.size();
  std::uint32_t offset = 0;
  for (const char* axis : {"x", "y", "z"}) {
    msg.fields.push_back(Field(axis, offset, pcl::PCLPointField::FLOAT32));
    offset += 4;
  }
  const bool colours = cloud.has_colours();
  if (colours) {
    msg.fields.push_back(Field("rgb", offset, pcl::PCLPointField::FLOAT32));
    offset += 4;
  }
  if (labels) {
    msg.fields.push_back(Field("label", offset, pcl::PCLPointField::UINT32));
    offset += 4;
  }
  msg.point_step = offset;
  msg.row_step = offset * cloud.width;
  msg.data.resize(static_cast<std::size_t>(offset) * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* out = msg.data.data() + i * offset;
    std::memcpy(out, cloud.points[i].data(), 12);
    std::uint32_t o = 12;
    if (colours) {
      const Rgb c = cloud.colours[i];
      const std::uint32_t packed =
          (static_cast<std::uint32_t>(c.r) << 16) | (static_cast<std::uint32_t>(c.g) << 8) | c.b;
      std::memcpy(out + o, &packed, 4);
      o += 4;
    }
    if (labels) std::memcpy(out + o, &(*labels)[i], 4);
  }

  const Eigen::Vector4f origin(static_cast<float>(cloud.X_base_sensor.translation().x()),
                               static_cast<float>(cloud.X_base_sensor.translation().y()),
                               static_cast<float>(cloud.X_base_sensor.translation().z()), 0.0f);
  const Eigen::Quaternionf orientation(
      Eigen::Quaterniond(cloud.X_base_sensor.linear()).normalized().cast<float>());
  pcl::PCDWriter writer;
  int status = -1;
  try {
    switch (encoding) {
      case PcdEncoding::kAscii:
        status = writer.writeASCII(path, msg, origin, orientation, 9);
        break;
      case PcdEncoding::kBinary:
        status = writer.writeBinary(path, msg, origin, orientation);
        break;
      case PcdEncoding::kBinaryCompressed:
        status = writer.writeBinaryCompressed(path, msg, origin, orientation);
        break;
    }
  } catch (const pcl::PCLException& e) {
    throw PcdError(path + ": cannot write PCD: " + e.detailedMessage());
  }
  if (status != 0) throw PcdError(path + ": cannot write PCD (is the folder writable?)");
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Splits a line as PCL's PCD reader does: on spaces, tabs and carriage returns.
std::vector<std::string> PcdTokens(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t end = line.find_first_of(" \t\r", i);
    const std::size_t stop = end == std::string::npos ? line.size() : end;
    if (stop > i) out.push_back(line.substr(i, stop - i));
    i = stop + 1;
  }
  return out;
}

PcdError NotValid(const std::string& path, const std::string& why) {
  return PcdError(path + ": not a valid PCD file: " + why);
}

// The header's entries, as written.
struct PcdHeader {
  std::vector<std::string> fields, sizes, types, counts;
  long long width = -1, height = -1, points = -1;
  std::string data;
};

// The size of the point data the header promises.
struct PcdLayout {
  std::uint64_t points = 0;  // WIDTH x HEIGHT
  std::uint64_t point_step = 0;
  std::uint64_t values_per_point = 0;
};

// A header value that must be one integer from 0 to 2^32 - 1.
long long HeaderInteger(const std::vector<std::string>& values, const std::string& what,
                        const std::string& path) {
  if (values.size() != 1) throw NotValid(path, what + " needs one value");
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(values[0].c_str(), &end, 10);
  if (*end != '\0' || errno != 0 || v < 0 || v > 0xffffffffLL)
    throw NotValid(path, what + " must be an integer from 0 to 4294967295");
  return v;
}

// Reads the header lines up to DATA, in the order PCL expects them; leaves `in` after DATA.
PcdHeader ReadPcdHeader(std::ifstream& in, const std::string& path) {
  const auto bad = [&](const std::string& why) { return NotValid(path, why); };
  PcdHeader h;
  std::string line;
  const std::vector<std::string> order = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                          "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::size_t next = 0;
  while (h.data.empty() && std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.size() > 4096) throw bad("header line too long");
    // PCL and we must read the same words: no separators but space, tab and carriage return.
    for (const char c : line) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r')
        throw bad("header line '" + line.substr(0, 40) + "' has a control character");
    }
    std::vector<std::string> values = PcdTokens(line);
    if (values.empty() || line[0] == ' ' || line[0] == '\t')
      throw bad("header line '" + line.substr(0, 40) + "' does not start with a keyword");
    const std::string key = values.front();
    values.erase(values.begin());
    std::size_t k = next;
    while (k < order.size() && order[k] != key) ++k;
    if (k == order.size()) throw bad("unexpected header line '" + line.substr(0, 40) + "'");
    next = k + 1;
    if (key == "FIELDS") h.fields = values;
    if (key == "SIZE") h.sizes = values;
    if (key == "TYPE") h.types = values;
    if (key == "COUNT") h.counts = values;
    if (key == "WIDTH") h.width = HeaderInteger(values, "WIDTH", path);
    if (key == "HEIGHT") h.height = HeaderInteger(values, "HEIGHT", path);
    if (key == "POINTS") h.points = HeaderInteger(values, "POINTS", path);
    if (key == "DATA") {
      if (values.size() != 1) throw bad("DATA needs one value");
      h.data = values[0];
    }
  }
  return h;
}

// Checks that the header is complete and consistent, and says how much data it promises.
PcdLayout CheckPcdHeader(const PcdHeader& h, const std::string& path) {
  const auto bad = [&](const std::string& why) { return NotValid(path, why); };
  if (h.data.empty()) throw bad("no DATA line (is this a PCD file?)");
  if (h.fields.empty()) throw bad("no FIELDS");
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
      (!h.counts.empty() && h.counts.size() != h.fields.size())) {
    throw bad("FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  }
  if (h.width < 0 || h.height < 0) throw bad("WIDTH and HEIGHT are required");
  // Both are at most 2^32 - 1, so the product fits; PCL counts points in 32 bits.
  PcdLayout layout;
  const std::uint64_t n =
      static_cast<std::uint64_t>(h.width) * static_cast<std::uint64_t>(h.height);
  if (h.points >= 0 && static_cast<std::uint64_t>(h.points) != n)
    throw bad("POINTS is not WIDTH x HEIGHT");
  if (n > 0xffffffffULL) throw bad("WIDTH x HEIGHT is more than 4294967295 points");
  layout.points = n;
  // At most 2048 fields x 100000 x 8 bytes: no overflow below.
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if (h.sizes[i] != "1" && h.sizes[i] != "2" && h.sizes[i] != "4" && h.sizes[i] != "8") {
      throw bad("field " + h.fields[i] + " has SIZE " + h.sizes[i] + " (1, 2, 4 or 8 expected)");
    }
    if (h.types[i] != "I" && h.types[i] != "U" && h.types[i] != "F") {
      throw bad("field " + h.fields[i] + " has TYPE " + h.types[i] + " (I, U or F expected)");
    }
    long long count = 1;
    if (!h.counts.empty()) {
      char* end = nullptr;
      count = std::strtoll(h.counts[i].c_str(), &end, 10);
      if (*end != '\0' || count < 1 || count > 100000)
        throw bad("field " + h.fields[i] + " has a bad COUNT");
    }
    layout.point_step += static_cast<std::uint64_t>(count) * std::stoull(h.sizes[i]);
    layout.values_per_point += static_cast<std::uint64_t>(count);
  }
  return layout;
}

// Exactly one line of values_per_point numbers per point (PCL reads a short line as a point at
// the origin). Each number takes a byte or more: no scan of a too-short file.
void CheckAsciiPoints(std::ifstream& in, std::streamoff body, std::uint64_t body_size,
                      const PcdLayout& layout, const std::string& path) {
  const auto bad = [&](const std::string& why) { return NotValid(path, why); };
  const std::uint64_t n = layout.points;
  const std::uint64_t values_per_point = layout.values_per_point;
  if (n > body_size / values_per_point) throw bad("truncated: the header promises more points");
  in.seekg(body);
  std::string line;
  std::uint64_t lines = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;  // PCL skips empty lines, and reads a blank one as a point
    const std::vector<std::string> words = PcdTokens(line);
    ++lines;
    const std::string where = "point line " + std::to_string(lines);
    if (lines > n) throw bad("more point lines than WIDTH x HEIGHT");
    if (words.size() != values_per_point) {
      throw bad(where + " has " + std::to_string(words.size()) + " values, not " +
                std::to_string(values_per_point));
    }
    for (const std::string& w : words) {
      char* end = nullptr;
      std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0')
        throw bad(where + ": '" + w.substr(0, 20) + "' is not a number");
    }
  }
  if (lines < n) throw bad("truncated: the header promises more points");
}

// PCL 1.13 goes on reading header lines after DATA, up to the first line that is neither empty,
// a comment nor a keyword line: point data that starts like "DATA" or "WIDTH 9" would be read
// as header (a lone "DATA" threw std::out_of_range out of PCL).
void CheckNoHeaderAfterData(std::ifstream& in, std::streamoff body, const std::string& path) {
  in.clear();
  in.seekg(body);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word.rfind('#', 0) == 0) continue;
    for (const char* keyword : {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH",
                                "HEIGHT", "VIEWPOINT", "POINTS", "DATA"}) {
      if (word.rfind(keyword, 0) == 0) {
        throw NotValid(path, std::string("the point data starts with '") + keyword +
                                 "', which PCL would read as a header line");
      }
    }
    break;
  }
  in.clear();
}

// The compressed block's two sizes against the header and the file.
void CheckCompressedBlock(std::ifstream& in, std::streamoff body, std::uint64_t body_size,
                          const PcdLayout& layout, const std::string& path) {
  const auto bad = [&](const std::string& why) { return NotValid(path, why); };
  in.seekg(body);
  std::uint32_t sizes_le[2] = {0, 0};
  in.read(reinterpret_cast<char*>(sizes_le), sizeof(sizes_le));
  if (!in) throw bad("truncated: no compressed block");
  if (static_cast<std::uint64_t>(sizes_le[1]) != layout.points * layout.point_step) {
    throw bad("compressed block does not hold WIDTH x HEIGHT points");
  }
  if (body_size - 8 < sizes_le[0]) {
    throw bad("truncated: the compressed block is shorter than its header says");
  }
  // LZF expands 3 bytes to at most 264 (liblzf's longest back reference): a block claiming more
  // is corrupt, and PCL would allocate all of it before finding out.
  if (static_cast<std::uint64_t>(sizes_le[1]) > 88 * static_cast<std::uint64_t>(sizes_le[0])) {
    throw bad("the compressed block is too small for the data it claims to hold");
  }
}

// PCL 1.13's PCDReader crashes on some malformed files (a text file without a PCD header, for
// one), allocates what the header claims before reading (WIDTH 4294967295 in a 100-byte file),
// and reads an ASCII line with too few values as a point at the origin; so every file is checked
// here first: a complete, consistent header, and as much data as the header promises (every
// ASCII point line complete). Throws PcdError.
void CheckPcdFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PcdError(path + ": cannot open");
  const PcdHeader header = ReadPcdHeader(in, path);
  const PcdLayout layout = CheckPcdHeader(header, path);
  std::streamoff body = in.tellg();  // -1 when the DATA line ends the file
  in.clear();
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  if (body < 0) body = static_cast<std::streamoff>(file_size);
  const std::uint64_t body_size = file_size - static_cast<std::uint64_t>(body);
  if (header.data == "ascii") {
    CheckAsciiPoints(in, body, body_size, layout, path);
    return;
  }
  CheckNoHeaderAfterData(in, body, path);
  if (header.data == "binary") {
    if (body_size < layout.points * layout.point_step)
      throw NotValid(path, "truncated: the header promises more data");
    return;
  }
  if (header.data != "binary_compressed")
    throw NotValid(path, "DATA " + header.data + " (ascii, binary or binary_compressed expected)");
  CheckCompressedBlock(in, body, body_size, layout, path);
}

float ReadAsFloat(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return static_cast<float>(v);
    }
    default:
      return std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace

void WritePcd(const PointCloud& cloud, const std::string& path, PcdEncoding encoding) {
  Write(cloud, nullptr, path, encoding);
}

void WriteLabelledPcd(const PointCloud& cloud, const std::vector<std::uint32_t>& labels,
                      const std::string& path, PcdEncoding encoding) {
  Write(cloud, &labels, path, encoding);
}

PcdContents ReadPcd(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw PcdError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw PcdError(path + ": is a folder, not a PCD file");
  CheckPcdFile(path);
  QuietPcl();
  pcl::PCLPointCloud2 msg;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int status = -1;
  try {
    status = reader.read(path, msg, origin, orientation, version);
  } catch (const pcl::PCLException& e) {
    throw PcdError(path + ": not a readable PCD file: " + e.detailedMessage());
  }
  if (status < 0) {
    throw PcdError(path + ": not a readable PCD file (bad header or truncated data)");
  }
  const pcl::PCLPointField* fx = FindField(msg, "x");
  const pcl::PCLPointField* fy = FindField(msg, "y");
  const pcl::PCLPointField* fz = FindField(msg, "z");
  if (!fx || !fy || !fz) throw PcdError(path + ": has no x, y, z fields");
  for (const auto* f : {fx, fy, fz}) {
    if (f->datatype != pcl::PCLPointField::FLOAT32 && f->datatype != pcl::PCLPointField::FLOAT64) {
      throw PcdError(path + ": field " + f->name + " must be a float (F 4 or F 8)");
    }
  }
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  const auto width_of = [](const pcl::PCLPointField* f) {
    return f->datatype == pcl::PCLPointField::FLOAT64 ? 8u : 4u;
  };
  const pcl::PCLPointField* frgb = FindField(msg, "rgb");
  if (!frgb) frgb = FindField(msg, "rgba");
  const pcl::PCLPointField* flabel = FindField(msg, "label");
  if (flabel && flabel->datatype != pcl::PCLPointField::UINT32 &&
      flabel->datatype != pcl::PCLPointField::INT32) {
    throw PcdError(path + ": field label must be a 4-byte integer (U 4 or I 4)");
  }
  std::uint32_t needed = 0;
  for (const auto* f : {fx, fy, fz}) needed = std::max(needed, f->offset + width_of(f));
  if (frgb) needed = std::max(needed, frgb->offset + 4);
  if (flabel) needed = std::max(needed, flabel->offset + 4);
  if (msg.point_step < needed || msg.data.size() < n * msg.point_step) {
    throw PcdError(path + ": point data is shorter than its header promises");
  }
  if (!(std::abs(orientation.norm() - 1.0f) <= 1e-3f) || !origin.head<3>().allFinite()) {
    throw PcdError(path + ": VIEWPOINT is not a valid pose (the quaternion must be unit length)");
  }

  PcdContents out;
  PointCloud& cloud = out.cloud;
  cloud.width = msg.width;
  cloud.height = msg.height;
  cloud.points.resize(n);
  if (frgb) cloud.colours.resize(n);
  if (flabel) out.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = msg.data.data() + i * msg.point_step;
    cloud.points[i] = {ReadAsFloat(p + fx->offset, fx->datatype),
                       ReadAsFloat(p + fy->offset, fy->datatype),
                       ReadAsFloat(p + fz->offset, fz->datatype)};
    if (frgb) {
      std::uint32_t packed;
      std::memcpy(&packed, p + frgb->offset, 4);
      cloud.colours[i] = Rgb{static_cast<std::uint8_t>((packed >> 16) & 0xff),
                             static_cast<std::uint8_t>((packed >> 8) & 0xff),
                             static_cast<std::uint8_t>(packed & 0xff)};
    }
    if (flabel) std::memcpy(&out.labels[i], p + flabel->offset, 4);
  }
  cloud.X_base_sensor = Eigen::Isometry3d::Identity();
  cloud.X_base_sensor.linear() = orientation.normalized().cast<double>().toRotationMatrix();
  cloud.X_base_sensor.translation() = origin.head<3>().cast<double>();
  return out;
}

}  // namespace pickplace::drivers
