#include "segmentation/surface_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <Eigen/Eigenvalues>

namespace pickplace::segmentation {
namespace {

using worldmodel::PointCloud;
using worldmodel::Rgb;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
// Angular pitch of a 640-pixel-wide Kinect image (525 px focal length), used only when a cloud
// has too few neighbouring points to measure its own.
constexpr double kFallbackPitchRad = 1.0 / 525.0;

void CheckParams(const SamplingParams& p) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (p.grid_stride < 1 || p.grid_stride > 64) {
    throw std::invalid_argument("SamplingParams: grid_stride must be in [1, 64], got " +
                                std::to_string(p.grid_stride));
  }
  if (p.normal_radius < 1 || p.normal_radius > 64) {
    throw std::invalid_argument("SamplingParams: normal_radius must be in [1, 64], got " +
                                std::to_string(p.normal_radius));
  }
  if (!positive(p.voxel_size_m) || !positive(p.normal_radius_m)) {
    throw std::invalid_argument("SamplingParams: voxel_size_m and normal_radius_m must be > 0");
  }
  if (!(std::isfinite(p.noise.sigma_at_1m_m) && p.noise.sigma_at_1m_m >= 0.0) ||
      !positive(p.noise.max_jump_spacings)) {
    throw std::invalid_argument("NoiseModel: sigma_at_1m_m must be >= 0 and max_jump_spacings > 0");
  }
}

// Median angle between the rays of horizontally adjacent pixels: the sensor's angular pitch.
double MeasurePitch(const PointCloud& cloud) {
  std::vector<double> angles;
  const std::uint32_t w = cloud.width;
  const std::size_t n = cloud.size();
  const std::size_t step = std::max<std::size_t>(1, n / 4000);
  for (std::size_t i = 0; i + 1 < n && angles.size() < 4000; i += step) {
    if ((i + 1) % w == 0) continue;
    const Eigen::Vector3f& a = cloud.points[i];
    const Eigen::Vector3f& b = cloud.points[i + 1];
    if (!a.allFinite() || !b.allFinite()) continue;
    const double na = a.norm(), nb = b.norm();
    if (na <= 0.0 || nb <= 0.0) continue;
    const double c = std::clamp(static_cast<double>(a.dot(b)) / (na * nb), -1.0, 1.0);
    angles.push_back(std::acos(c));
  }
  if (angles.size() < 20) return kFallbackPitchRad;
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  const double median = angles[angles.size() / 2];
  return median > 1e-5 ? median : kFallbackPitchRad;
}

void OrientTowardsSensor(Eigen::Vector3f& n, const Eigen::Vector3f& p) {
  if (n.dot(p) > 0.0f) n = -n;
}

// Integral image of positions and counts, (W + 1) x (H + 1), zero first row and column; the
// four sums of a cell are stored together for locality.
class Integral {
 public:
  Integral(int w, int h)
      : w_(w), data_(static_cast<std::size_t>(w + 1) * (h + 1), Eigen::Vector4d::Zero()) {}
  Eigen::Vector4d& At(int r, int c) { return data_[static_cast<std::size_t>(r) * (w_ + 1) + c]; }
  const Eigen::Vector4d& At(int r, int c) const {
    return data_[static_cast<std::size_t>(r) * (w_ + 1) + c];
  }
  // Sum over rows [r0, r1], columns [c0, c1] (inclusive): x, y, z, count.
  Eigen::Vector4d Sum(int r0, int r1, int c0, int c1) const {
    return At(r1 + 1, c1 + 1) - At(r0, c1 + 1) - At(r1 + 1, c0) + At(r0, c0);
  }

 private:
  int w_;
  std::vector<Eigen::Vector4d> data_;
};

// Each block becomes the mean of its points near the nearest one, so that a block straddling a
// depth edge takes the front surface instead of a point floating in between. Squared ranges
// keep it to one square root per block. Fills the per-sample vectors of `s` (sized already) and
// sample_of_point.
void AverageBlocks(const PointCloud& cloud, const SamplingParams& params, SurfaceSamples& s) {
  const int s_ = params.grid_stride;
  const int W = s.grid_width, H = s.grid_height;
  const bool colours = cloud.has_colours();
  const int cw = static_cast<int>(cloud.width), ch = static_cast<int>(cloud.height);
  // One pass over each block's points: their squared ranges are kept for the mean.
  std::vector<float> block_range2(static_cast<std::size_t>(s_) * s_);
  std::vector<std::uint32_t> block_index(block_range2.size());
  for (int br = 0; br < H; ++br) {
    const int r0 = br * s_, r1 = std::min(ch, (br + 1) * s_);
    for (int bc = 0; bc < W; ++bc) {
      const std::size_t k = static_cast<std::size_t>(br) * W + bc;
      const int c0 = bc * s_, c1 = std::min(cw, (bc + 1) * s_);
      float min_range2 = std::numeric_limits<float>::infinity();
      std::size_t m = 0;
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * cw + c;
          const Eigen::Vector3f& p = cloud.points[i];
          if (!p.allFinite()) continue;
          const float range2 = p.squaredNorm();
          if (!(range2 > 0.0f)) continue;
          s.sample_of_point[i] = static_cast<std::int32_t>(k);
          min_range2 = std::min(min_range2, range2);
          block_range2[m] = range2;
          block_index[m] = static_cast<std::uint32_t>(i);
          ++m;
        }
      }
      if (m == 0) continue;
      const double rmin = std::sqrt(static_cast<double>(min_range2));
      const double limit = rmin + s.MaxJump(rmin, params.noise);
      const float keep2 = static_cast<float>(limit * limit);
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      int cr = 0, cg = 0, cb = 0;
      std::uint32_t count = 0;
      for (std::size_t j = 0; j < m; ++j) {
        if (block_range2[j] > keep2) continue;
        const std::size_t i = block_index[j];
        sum += cloud.points[i];
        if (colours) {
          cr += cloud.colours[i].r;
          cg += cloud.colours[i].g;
          cb += cloud.colours[i].b;
        }
        ++count;
      }
      s.point_count[k] = count;
      s.valid[k] = 1;
      s.position[k] = sum / static_cast<float>(count);
      s.range[k] = s.position[k].norm();
      if (colours) {
        const auto avg = [count](int v) {
          return static_cast<std::uint8_t>((v + static_cast<int>(count) / 2) /
                                           static_cast<int>(count));
        };
        s.colour[k] = Rgb{avg(cr), avg(cg), avg(cb)};
      }
    }
  }
}

// The neighbour graph (s.edges) of grid 4-neighbours closer than the jump tolerance; returns the
// depth-discontinuity map: 1 for the samples on either side of a missing edge.
std::vector<std::uint8_t> ConnectNeighbours(const SamplingParams& params, SurfaceSamples& s) {
  const int W = s.grid_width, H = s.grid_height;
  const std::size_t n = s.size();
  s.edges.reserve(2 * n);
  std::vector<std::uint8_t> edge_sample(n, 0);
  std::vector<float> jump2(n, 0.0f);
  for (std::size_t k = 0; k < n; ++k) {
    if (!s.valid[k]) continue;
    const double jump = s.MaxJump(s.range[k], params.noise);
    jump2[k] = static_cast<float>(jump * jump);
  }
  // The tolerance at the nearer of the two ranges.
  const auto connected = [&](std::size_t a, std::size_t b) {
    if (!s.valid[a] || !s.valid[b]) return false;
    return (s.position[a] - s.position[b]).squaredNorm() <= std::min(jump2[a], jump2[b]);
  };
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * W + c;
      if (!s.valid[k]) continue;
      if (c + 1 < W) {
        if (connected(k, k + 1)) {
          s.edges.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k + 1)});
        } else {
          edge_sample[k] = 1;
          edge_sample[k + 1] = 1;
        }
      }
      if (r + 1 < H) {
        if (connected(k, k + W)) {
          s.edges.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k + W)});
        } else {
          edge_sample[k] = 1;
          edge_sample[k + W] = 1;
        }
      }
    }
  }
  return edge_sample;
}

// Chessboard distance of every sample to the nearest discontinuity or invalid sample (two-pass
// chamfer), in samples.
std::vector<int> DistanceToDiscontinuity(const SurfaceSamples& s,
                                         const std::vector<std::uint8_t>& edge_sample) {
  const int W = s.grid_width, H = s.grid_height;
  const std::size_t n = s.size();
  const int kFar = 1 << 20;
  std::vector<int> dist(n);
  for (std::size_t k = 0; k < n; ++k) dist[k] = (edge_sample[k] || !s.valid[k]) ? 0 : kFar;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      int& d = dist[static_cast<std::size_t>(r) * W + c];
      if (d == 0) continue;
      if (c > 0) d = std::min(d, dist[static_cast<std::size_t>(r) * W + c - 1] + 1);
      if (r > 0) {
        const std::size_t up = static_cast<std::size_t>(r - 1) * W + c;
        d = std::min(d, dist[up] + 1);
        if (c > 0) d = std::min(d, dist[up - 1] + 1);
        if (c + 1 < W) d = std::min(d, dist[up + 1] + 1);
      }
    }
  }
  for (int r = H - 1; r >= 0; --r) {
    for (int c = W - 1; c >= 0; --c) {
      int& d = dist[static_cast<std::size_t>(r) * W + c];
      if (d == 0) continue;
      if (c + 1 < W) d = std::min(d, dist[static_cast<std::size_t>(r) * W + c + 1] + 1);
      if (r + 1 < H) {
        const std::size_t down = static_cast<std::size_t>(r + 1) * W + c;
        d = std::min(d, dist[down] + 1);
        if (c > 0) d = std::min(d, dist[down - 1] + 1);
        if (c + 1 < W) d = std::min(d, dist[down + 1] + 1);
      }
    }
  }
  return dist;
}

// Normals of the samples away from discontinuities (dist > 0), from integral images over a box
// that shrinks to stay clear of them.
void GradientNormals(const SamplingParams& params, const std::vector<int>& dist,
                     SurfaceSamples& s) {
  const int W = s.grid_width, H = s.grid_height;
  // Integral images of the samples away from discontinuities.
  Integral sums(W, H);
  for (int r = 0; r < H; ++r) {
    Eigen::Vector4d row = Eigen::Vector4d::Zero();
    for (int c = 0; c < W; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * W + c;
      if (dist[k] > 0) {
        row += Eigen::Vector4d(s.position[k].x(), s.position[k].y(), s.position[k].z(), 1.0);
      }
      sums.At(r + 1, c + 1) = sums.At(r, c + 1) + row;
    }
  }
  // Average 3D gradient: the normal is the cross product of the differences between the means of
  // the right and left, and of the lower and upper halves of the box. Next to a discontinuity a
  // half may hold no sample; the middle row or column (which holds the sample itself) stands in,
  // giving a one-sided difference. Each of the two three-way splits of the box costs eight
  // integral-image lookups.
  const auto mean = [](const Eigen::Vector4d& sum, Eigen::Vector3d& out) {
    if (sum.w() < 0.5) return false;
    out = sum.head<3>() / sum.w();
    return true;
  };
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * W + c;
      if (dist[k] == 0) continue;
      const int b = std::min(params.normal_radius, dist[k]);
      const int r0 = std::max(r - b, 0), r1 = std::min(r + b, H - 1);
      const int c0 = std::max(c - b, 0), c1 = std::min(c + b, W - 1);
      // Columns [c0, c - 1], [c, c], [c + 1, c1] of rows [r0, r1].
      const auto column_prefix = [&](int x) {
        return Eigen::Vector4d(sums.At(r1 + 1, x) - sums.At(r0, x));
      };
      const Eigen::Vector4d h0 = column_prefix(c0), h1 = column_prefix(c),
                            h2 = column_prefix(c + 1), h3 = column_prefix(c1 + 1);
      // Rows [r0, r - 1], [r, r], [r + 1, r1] of columns [c0, c1].
      const auto row_prefix = [&](int y) {
        return Eigen::Vector4d(sums.At(y, c1 + 1) - sums.At(y, c0));
      };
      const Eigen::Vector4d v0 = row_prefix(r0), v1 = row_prefix(r), v2 = row_prefix(r + 1),
                            v3 = row_prefix(r1 + 1);
      Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = left, top = left, bottom = left,
                      column = left, row = left;
      if (!mean(h2 - h1, column) || !mean(v2 - v1, row)) continue;
      if (!mean(h1 - h0, left)) left = column;
      if (!mean(h3 - h2, right)) right = column;
      if (!mean(v1 - v0, top)) top = row;
      if (!mean(v3 - v2, bottom)) bottom = row;
      const Eigen::Vector3d nrm = (right - left).cross(bottom - top);
      const double len = nrm.norm();
      if (!(len > 0.0)) continue;
      Eigen::Vector3f nf = (nrm / len).cast<float>();
      OrientTowardsSensor(nf, s.position[k]);
      s.normal[k] = nf;
    }
  }
}

// Samples on a discontinuity take the normal of the nearest connected neighbour that has one.
void FillDiscontinuityNormals(const SamplingParams& params, SurfaceSamples& s) {
  const int W = s.grid_width, H = s.grid_height;
  std::vector<Eigen::Vector3f> filled = s.normal;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * W + c;
      if (!s.valid[k] || s.normal[k].allFinite()) continue;
      double best = std::numeric_limits<double>::infinity();
      const double jump = s.MaxJump(s.range[k], params.noise);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= H || cc >= W) continue;
          const std::size_t j = static_cast<std::size_t>(rr) * W + cc;
          if (!s.valid[j] || !s.normal[j].allFinite()) continue;
          const double d = (s.position[j] - s.position[k]).norm();
          if (d <= jump && d < best) {
            best = d;
            filled[k] = s.normal[j];
          }
        }
      }
    }
  }
  s.normal.swap(filled);
}

void SampleOrganized(const PointCloud& cloud, const SamplingParams& params, SurfaceSamples& s) {
  const int s_ = params.grid_stride;
  const int W = (static_cast<int>(cloud.width) + s_ - 1) / s_;
  const int H = (static_cast<int>(cloud.height) + s_ - 1) / s_;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  s.organized = true;
  s.grid_width = W;
  s.grid_height = H;
  s.stride = s_;
  s.spacing_per_m = MeasurePitch(cloud) * s_;
  s.valid.assign(n, 0);
  s.position.assign(n, Eigen::Vector3f::Constant(kNan));
  s.normal.assign(n, Eigen::Vector3f::Constant(kNan));
  s.colour.assign(n, Rgb{});
  s.range.assign(n, kNan);
  s.point_count.assign(n, 0);
  s.sample_of_point.assign(cloud.size(), -1);

  AverageBlocks(cloud, params, s);
  const std::vector<std::uint8_t> edge_sample = ConnectNeighbours(params, s);
  const std::vector<int> dist = DistanceToDiscontinuity(s, edge_sample);
  GradientNormals(params, dist, s);
  FillDiscontinuityNormals(params, s);
}

void SampleUnorganized(const PointCloud& cloud, const SamplingParams& params, SurfaceSamples& s) {
  s.organized = false;
  s.voxel_size_m = params.voxel_size_m;
  s.sample_of_point.assign(cloud.size(), -1);
  const double inv_voxel = 1.0 / params.voxel_size_m;
  std::unordered_map<std::uint64_t, std::int32_t> voxel_sample;
  std::vector<Eigen::Vector3d> sum;
  std::vector<Eigen::Vector3d> colour_sum;
  const bool colours = cloud.has_colours();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    const auto key_of = [&](float v) {
      const double q = std::floor(v * inv_voxel) + (1 << 20);
      return static_cast<std::uint64_t>(std::clamp(q, 0.0, double((1 << 21) - 1)));
    };
    const std::uint64_t key = (key_of(p.x()) << 42) | (key_of(p.y()) << 21) | key_of(p.z());
    auto [it, inserted] = voxel_sample.emplace(key, static_cast<std::int32_t>(sum.size()));
    if (inserted) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      colour_sum.emplace_back(Eigen::Vector3d::Zero());
      s.point_count.push_back(0);
    }
    const std::int32_t k = it->second;
    s.sample_of_point[i] = k;
    sum[k] += p.cast<double>();
    if (colours) {
      colour_sum[k] += Eigen::Vector3d(cloud.colours[i].r, cloud.colours[i].g, cloud.colours[i].b);
    }
    ++s.point_count[k];
  }
  const std::size_t n = sum.size();
  s.valid.assign(n, 1);
  s.position.resize(n);
  s.normal.assign(n, Eigen::Vector3f::Constant(kNan));
  s.colour.assign(n, Rgb{});
  s.range.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double inv = 1.0 / s.point_count[k];
    s.position[k] = (sum[k] * inv).cast<float>();
    s.range[k] = s.position[k].norm();
    if (colours) {
      const Eigen::Vector3d c = colour_sum[k] * inv;
      s.colour[k] = Rgb{static_cast<std::uint8_t>(std::lround(c.x())),
                        static_cast<std::uint8_t>(std::lround(c.y())),
                        static_cast<std::uint8_t>(std::lround(c.z()))};
    }
  }
  if (n == 0) return;

  // k-d tree neighbourhoods: PCA normals over normal_radius_m, graph edges within 1.8 voxels.
  pcl::PointCloud<pcl::PointXYZ>::Ptr tree_cloud(new pcl::PointCloud<pcl::PointXYZ>);
  tree_cloud->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    (*tree_cloud)[k] = pcl::PointXYZ(s.position[k].x(), s.position[k].y(), s.position[k].z());
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(tree_cloud);
  const double edge_radius = 1.8 * params.voxel_size_m;
  const double search_radius = std::max(params.normal_radius_m, edge_radius);
  std::vector<int> found;
  std::vector<float> found_d2;
  for (std::size_t k = 0; k < n; ++k) {
    tree.radiusSearch((*tree_cloud)[k], search_radius, found, found_d2);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (std::size_t j = 0; j < found.size(); ++j) {
      if (found_d2[j] <= params.normal_radius_m * params.normal_radius_m) {
        mean += s.position[found[j]].cast<double>();
        ++count;
      }
      if (static_cast<std::size_t>(found[j]) > k && found_d2[j] <= edge_radius * edge_radius) {
        s.edges.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(found[j])});
      }
    }
    if (count < 3) continue;
    mean /= count;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < found.size(); ++j) {
      if (found_d2[j] > params.normal_radius_m * params.normal_radius_m) continue;
      const Eigen::Vector3d d = s.position[found[j]].cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    Eigen::Vector3f nf = eig.eigenvectors().col(0).cast<float>();
    if (!nf.allFinite()) continue;
    OrientTowardsSensor(nf, s.position[k]);
    s.normal[k] = nf;
  }
  std::sort(s.edges.begin(), s.edges.end());
}

}  // namespace

SurfaceSamples SampleSurface(const PointCloud& cloud, const SamplingParams& params) {
  cloud.Validate();
  CheckParams(params);
  SurfaceSamples samples;
  if (cloud.organized()) {
    SampleOrganized(cloud, params, samples);
  } else {
    SampleUnorganized(cloud, params, samples);
  }
  return samples;
}

}  // namespace pickplace::segmentation
