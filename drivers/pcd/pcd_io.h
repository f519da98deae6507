#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "worldmodel/point_cloud.h"

namespace pickplace::drivers {

/// A PCD file that cannot be read or written; the message names the file and the problem.
class PcdError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How the point data is stored. All three are standard PCD and open in pcl_viewer.
enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Writes a cloud as PCD: fields x y z (and rgb when the cloud has colours), WIDTH/HEIGHT as the
/// cloud's (organized clouds stay organized, NaN points kept), and the sensor pose X_base_sensor in
/// VIEWPOINT, so that applying VIEWPOINT gives base_link coordinates (stored in float precision).
/// Throws PcdError when the file cannot be written, std::invalid_argument on an invalid cloud.
void WritePcd(const worldmodel::PointCloud& cloud, const std::string& path,
              PcdEncoding encoding = PcdEncoding::kBinaryCompressed);

/// Writes a cloud with one integer label per point (PCD field `label`, uint32), e.g. the layer of
/// a collision map or a segmentation. Throws as WritePcd, and std::invalid_argument when the
/// labels are not one per point.
void WriteLabelledPcd(const worldmodel::PointCloud& cloud, const std::vector<std::uint32_t>& labels,
                      const std::string& path,
                      PcdEncoding encoding = PcdEncoding::kBinaryCompressed);

/// A cloud read from PCD, with its labels when the file has a `label` field.
struct PcdContents {
  worldmodel::PointCloud cloud;
  std::vector<std::uint32_t> labels;  ///< empty without a label field
};

/// Reads any PCD file with float x, y, z fields (ASCII, binary or compressed; organized or
/// not), and rgb/rgba and label when present. The VIEWPOINT becomes cloud.X_base_sensor.
/// Throws PcdError for a missing or unreadable file, a malformed header, missing x/y/z fields,
/// truncated data, or a VIEWPOINT whose quaternion is not unit length.
PcdContents ReadPcd(const std::string& path);

}  // namespace pickplace::drivers
