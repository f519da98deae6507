#include "segmentation/object_segmenter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include <Eigen/Dense>

#include "segmentation/geometry_2d.h"
#include "segmentation/union_find.h"

namespace pickplace::segmentation {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::uint64_t PairKey(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// Counts per unordered pair (PairKey), sorted by key: a compact, deterministic multiset.
using PairCounts = std::vector<std::pair<std::uint64_t, std::uint32_t>>;

// Sorts by key and adds up the counts of equal keys.
PairCounts MergePairs(PairCounts pairs) {
  std::sort(pairs.begin(), pairs.end());
  PairCounts out;
  for (const auto& [key, count] : pairs) {
    if (!out.empty() && out.back().first == key) {
      out.back().second += count;
    } else {
      out.emplace_back(key, count);
    }
  }
  return out;
}

bool Contains(const PairCounts& pairs, std::uint64_t key) {
  const auto it = std::lower_bound(pairs.begin(), pairs.end(), key,
                                   [](const std::pair<std::uint64_t, std::uint32_t>& p,
                                      std::uint64_t k) { return p.first < k; });
  return it != pairs.end() && it->first == key;
}

// A piece: a small patch of one smooth surface.
struct Piece {
  Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  std::uint32_t samples = 0;
  std::uint32_t points = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  bool has_normal = false;
};

// The LCCP test for two pieces (Stein, Schoeler, Papon & Woergoetter, "Object Partitioning using
// Local Convexity", CVPR 2014): convex when the normals open away from each other along the line
// joining the centroids; flat-enough concave edges count as smooth; the sanity criterion rejects
// "convex" connections where the joining line runs nearly along the edge direction (steps).
bool Joinable(const Piece& a, const Piece& b, const ConvexityParams& params) {
  if (!a.has_normal || !b.has_normal) return true;
  Eigen::Vector3d d = a.centroid - b.centroid;
  const double len = d.norm();
  if (len < 1e-9) return true;
  d /= len;
  const double cos_beta = std::clamp(a.normal.dot(b.normal), -1.0, 1.0);
  const double beta = std::acos(cos_beta);
  const bool convex = (a.normal - b.normal).dot(d) > 0.0;
  // Concave but smooth: flat enough, or curving gently (the inside of a bowl) rather than
  // creasing (a box on a box): the radius of curvature len / beta is large.
  const bool smooth =
      beta < params.concavity_tolerance_rad || len >= params.min_concave_radius_m * beta;
  if (!convex && !smooth) return false;
  const Eigen::Vector3d s = a.normal.cross(b.normal);
  const double sn = s.norm();
  if (sn > 1e-6) {
    const double theta = std::acos(std::clamp(std::abs(d.dot(s)) / sn, 0.0, 1.0));
    const double beta_deg = beta / kDeg;
    const double theta_thresh = 60.0 * kDeg / (1.0 + std::exp(-0.25 * (beta_deg - 25.0)));
    if (theta < theta_thresh) return false;
  }
  return true;
}

// RMS residual of a quadric height field fitted to points in their principal frame; infinity for
// too few points.
double QuadricRms(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 12) return std::numeric_limits<double>::infinity();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Matrix3d axes = eig.eigenvectors();  // columns by increasing variance
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d q = axes.transpose() * (p - mean);
    const double u = q.z(), v = q.y(), w = q.x();
    Eigen::Matrix<double, 6, 1> row;
    row << 1.0, u, v, u * u, u * v, v * v;
    ata += row * row.transpose();
    atb += row * w;
  }
  const Eigen::Matrix<double, 6, 1> beta = ata.ldlt().solve(atb);
  double sum = 0.0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = axes.transpose() * (p - mean);
    const double u = q.z(), v = q.y(), w = q.x();
    Eigen::Matrix<double, 6, 1> row;
    row << 1.0, u, v, u * u, u * v, v * v;
    const double e = w - row.dot(beta);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(pts.size()));
}

// A colour histogram bin robust to shading: hue and saturation for coloured pixels, brightness
// for grey ones.
constexpr std::size_t kColourBins = 28;
std::size_t ColourBin(const worldmodel::Rgb& c) {
  const int mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b});
  const double v = mx / 255.0;
  const double sat = mx > 0 ? static_cast<double>(mx - mn) / mx : 0.0;
  if (sat < 0.2 || v < 0.15) return 24 + std::min<std::size_t>(3, static_cast<std::size_t>(v * 4));
  double hue;  // 0..6
  const double d = mx - mn;
  if (mx == c.r) {
    hue = std::fmod((c.g - c.b) / d + 6.0, 6.0);
  } else if (mx == c.g) {
    hue = (c.b - c.r) / d + 2.0;
  } else {
    hue = (c.r - c.g) / d + 4.0;
  }
  const std::size_t h = std::min<std::size_t>(11, static_cast<std::size_t>(hue * 2.0));
  return h * 2 + (sat < 0.5 ? 0 : 1);
}

// What the joining tests need to know about a segment.
struct SegmentInfo {
  std::vector<std::uint32_t> samples;
  std::vector<std::uint32_t> boundary;  // a subsample of its boundary samples (organized)
  std::array<double, kColourBins> histogram{};
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> fit_points;
  double rms = 0.0;
  std::uint32_t points = 0;
  std::optional<Circle2d> outline;  // circle through its outline on the table plane
  Eigen::AlignedBox3d bounds;
  double curvature = 0.0;  // per metre: > 0 convex, < 0 concave (seen from the sensor)
};

// Joins segments that belong to one object although no convex connection joins them: the pieces
// of an object cut apart by an occluder, and the inside and outside of a container (whose rim is
// too thin to connect them).
class SegmentJoiner {
 public:
  SegmentJoiner(const SurfaceSamples& s, const TableSamples& table,
                const ObjectSegmenterParams& params, std::vector<std::int32_t>& segment_of_sample,
                std::size_t segments)
      : s_(s),
        table_(table),
        params_(params),
        segment_of_sample_(segment_of_sample),
        count_(segments) {}

  // Returns the numbers of joins across occluders and of container joins.
  std::pair<std::size_t, std::size_t> Run(const PairCounts& adjacency) {
    info_.assign(count_, SegmentInfo{});
    for (std::size_t i = 0; i < s_.size(); ++i) {
      const std::int32_t g = segment_of_sample_[i];
      if (g >= 0) info_[g].samples.push_back(static_cast<std::uint32_t>(i));
    }
    for (std::size_t g = 0; g < count_; ++g) Describe(static_cast<std::int32_t>(g));
    UnionFind joined(count_);
    std::size_t occlusion_joins = 0, container_joins = 0;
    for (std::uint32_t a = 0; a < count_; ++a) {
      for (std::uint32_t b = a + 1; b < count_; ++b) {
        if (info_[a].points < static_cast<std::uint32_t>(params_.convexity.min_segment_points) ||
            info_[b].points < static_cast<std::uint32_t>(params_.convexity.min_segment_points)) {
          continue;
        }
        if (joined.Find(a) == joined.Find(b)) continue;
        if (params_.containers.enabled && ContainerParts(info_[a], info_[b])) {
          joined.Unite(a, b);
          ++container_joins;
        } else if (params_.occlusion.enabled && s_.organized &&
                   !Contains(adjacency, PairKey(a, b)) &&
                   Occluded(info_[a], info_[b], static_cast<std::int32_t>(a),
                            static_cast<std::int32_t>(b))) {
          joined.Unite(a, b);
          ++occlusion_joins;
        }
      }
    }
    // Appendages: a small segment next to a much larger object (a handle, a knob, the bottom
    // inside a pot) is part of it.
    std::vector<std::uint64_t> group_points(count_, 0);
    for (std::uint32_t g = 0; g < count_; ++g) group_points[joined.Find(g)] += info_[g].points;
    for (std::uint32_t a = 0; a < count_; ++a) {
      const std::uint32_t ga = joined.Find(a);
      if (group_points[ga] > static_cast<std::uint64_t>(params_.appendages.max_points)) continue;
      double best = params_.appendages.max_gap_m;
      std::int64_t target = -1;
      for (std::uint32_t b = 0; b < count_; ++b) {
        const std::uint32_t gb = joined.Find(b);
        if (gb == ga) continue;
        if (group_points[ga] > params_.appendages.max_fraction * group_points[gb]) continue;
        const double d = Distance(info_[a], info_[b], best);
        if (d <= best) {
          best = d;
          target = gb;
        }
      }
      if (target >= 0) {
        const std::uint64_t total = group_points[ga] + group_points[target];
        const std::uint32_t root = joined.Unite(ga, static_cast<std::uint32_t>(target));
        group_points[root] = total;
        ++appendage_joins_;
      }
    }
    for (auto& g : segment_of_sample_) {
      if (g >= 0) g = static_cast<std::int32_t>(joined.Find(static_cast<std::uint32_t>(g)));
    }
    return {occlusion_joins, container_joins};
  }

 private:
  void Describe(std::int32_t g) {
    SegmentInfo& info = info_[g];
    double total = 0.0;
    std::vector<std::uint32_t> boundary;
    std::vector<Eigen::Vector2d> uv;
    Eigen::Vector3d mean_p = Eigen::Vector3d::Zero();
    int with_normal = 0;
    for (std::uint32_t i : info.samples) {
      const double w = s_.point_count[i];
      info.histogram[ColourBin(s_.colour[i])] += w;
      total += w;
      info.points += s_.point_count[i];
      uv.push_back(table_.Project(s_.position[i].cast<double>()));
      info.bounds.extend(s_.position[i].cast<double>());
      if (s_.normal[i].allFinite()) {
        info.normal += s_.normal[i].cast<double>();
        mean_p += s_.position[i].cast<double>();
        ++with_normal;
      }
      if (s_.organized) {
        const int W = s_.grid_width, H = s_.grid_height;
        const int r = static_cast<int>(i) / W, c = static_cast<int>(i) % W;
        const bool edge = r == 0 || c == 0 || r == H - 1 || c == W - 1 ||
                          segment_of_sample_[i - 1] != g || segment_of_sample_[i + 1] != g ||
                          segment_of_sample_[i - W] != g || segment_of_sample_[i + W] != g;
        if (edge) boundary.push_back(i);
      }
    }
    for (double& h : info.histogram) h /= std::max(total, 1.0);
    if (with_normal > 0) {
      const Eigen::Vector3d mean_n = info.normal / with_normal;
      mean_p /= with_normal;
      double num = 0.0, den = 0.0;
      for (std::uint32_t i : info.samples) {
        if (!s_.normal[i].allFinite()) continue;
        const Eigen::Vector3d dp = s_.position[i].cast<double>() - mean_p;
        num += (s_.normal[i].cast<double>() - mean_n).dot(dp);
        den += dp.squaredNorm();
      }
      info.curvature = den > 0.0 ? num / den : 0.0;
      if (info.normal.norm() > 0.0) info.normal.normalize();
    }
    info.outline = FitCircle(ConvexHull2d(std::move(uv)));
    const std::size_t step = std::max<std::size_t>(1, boundary.size() / 96);
    for (std::size_t k = 0; k < boundary.size(); k += step) info.boundary.push_back(boundary[k]);
    const std::size_t fit_step = std::max<std::size_t>(1, info.samples.size() / 400);
    for (std::size_t k = 0; k < info.samples.size(); k += fit_step) {
      info.fit_points.push_back(s_.position[info.samples[k]].cast<double>());
    }
    info.rms = QuadricRms(info.fit_points);
  }

  // Smallest distance between the samples of two segments, or something larger than `limit`
  // when they are farther apart than that.
  double Distance(const SegmentInfo& a, const SegmentInfo& b, double limit) const {
    if (a.bounds.exteriorDistance(b.bounds) > limit) return std::numeric_limits<double>::infinity();
    Eigen::AlignedBox3d near_b = b.bounds;
    near_b.extend(b.bounds.min() - Eigen::Vector3d::Constant(limit));
    near_b.extend(b.bounds.max() + Eigen::Vector3d::Constant(limit));
    double best2 = std::numeric_limits<double>::infinity();
    for (std::uint32_t i : a.samples) {
      const Eigen::Vector3d p = s_.position[i].cast<double>();
      if (!near_b.contains(p)) continue;
      for (std::uint32_t j : b.samples) {
        best2 = std::min(best2, (s_.position[j].cast<double>() - p).squaredNorm());
      }
    }
    return std::sqrt(best2);
  }

  // The inside of a container is concave, and its outline on the table is an arc of the same
  // circle as the outline of the container's outside.
  bool ContainerParts(const SegmentInfo& a, const SegmentInfo& b) const {
    const double concave = -1.0 / params_.containers.max_radius_m;
    if (a.curvature > concave && b.curvature > concave) return false;
    if (!a.outline || !b.outline) return false;
    const double r = std::max(a.outline->radius_m, b.outline->radius_m);
    if (r > params_.containers.max_radius_m) return false;
    if (a.outline->rms_m > 0.25 * a.outline->radius_m ||
        b.outline->rms_m > 0.25 * b.outline->radius_m) {
      return false;
    }
    return (a.outline->center - b.outline->center).norm() <= params_.containers.max_offset * r &&
           std::abs(a.outline->radius_m - b.outline->radius_m) <= params_.containers.max_offset * r;
  }

  bool Occluded(const SegmentInfo& a, const SegmentInfo& b, std::int32_t ga, std::int32_t gb) {
    double similarity = 0.0;
    for (std::size_t k = 0; k < a.histogram.size(); ++k) {
      similarity += std::min(a.histogram[k], b.histogram[k]);
    }
    if (similarity < params_.occlusion.min_colour_similarity) return false;
    if (a.normal.dot(b.normal) < std::cos(params_.occlusion.max_union_normal_angle_rad))
      return false;

    // The nearest boundary samples in the image.
    const int W = s_.grid_width;
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t pa = 0, pb = 0;
    for (std::uint32_t i : a.boundary) {
      for (std::uint32_t j : b.boundary) {
        const double dr = static_cast<int>(i / W) - static_cast<int>(j / W);
        const double dc = static_cast<int>(i % W) - static_cast<int>(j % W);
        const double d2 = dr * dr + dc * dc;
        if (d2 < best) {
          best = d2;
          pa = i;
          pb = j;
        }
      }
    }
    const double diagonal = std::hypot(s_.grid_width, s_.grid_height);
    if (std::sqrt(best) > params_.occlusion.max_gap_fraction * diagonal) return false;
    if (!GapOccluded(pa, pb, ga, gb)) return false;

    // One smooth surface through both.
    std::vector<Eigen::Vector3d> both = a.fit_points;
    both.insert(both.end(), b.fit_points.begin(), b.fit_points.end());
    const double union_rms = QuadricRms(both);
    const double na = static_cast<double>(a.fit_points.size());
    const double nb = static_cast<double>(b.fit_points.size());
    const double separate = std::sqrt((na * a.rms * a.rms + nb * b.rms * b.rms) / (na + nb));
    return union_rms <=
           params_.occlusion.max_union_rms_ratio * separate + params_.occlusion.union_rms_slack_m;
  }

  // True when every visible sample on the image line between the two segments lies in front of
  // them (an occluder), with at least one such sample.
  bool GapOccluded(std::uint32_t from, std::uint32_t to, std::int32_t ga, std::int32_t gb) const {
    const int W = s_.grid_width;
    const int r0 = static_cast<int>(from) / W, c0 = static_cast<int>(from) % W;
    const int r1 = static_cast<int>(to) / W, c1 = static_cast<int>(to) % W;
    const int steps = std::max(std::abs(r1 - r0), std::abs(c1 - c0));
    if (steps < 2) return false;
    const double range0 = s_.range[from], range1 = s_.range[to];
    int in_front = 0, behind = 0;
    for (int k = 1; k < steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      const int r = static_cast<int>(std::lround(r0 + t * (r1 - r0)));
      const int c = static_cast<int>(std::lround(c0 + t * (c1 - c0)));
      const std::size_t i = static_cast<std::size_t>(r) * W + c;
      const std::int32_t g = segment_of_sample_[i];
      if (g == ga || g == gb) continue;
      if (!s_.valid[i]) continue;
      const double expected = range0 + t * (range1 - range0);
      if (s_.range[i] < expected - params_.occlusion.occluder_margin_m) {
        ++in_front;
      } else {
        ++behind;
      }
    }
    return in_front > 0 && behind <= 0.1 * (in_front + behind);
  }

  const SurfaceSamples& s_;
  const TableSamples& table_;
  const ObjectSegmenterParams& params_;
  std::vector<std::int32_t>& segment_of_sample_;
  std::size_t count_;
  std::vector<SegmentInfo> info_;

 public:
  std::size_t appendage_joins_ = 0;
};

// Stage 1: the samples in the prism above the table.
std::vector<std::uint8_t> SelectCandidates(const SurfaceSamples& s, const TableSamples& table,
                                           const TableFinderParams& table_params,
                                           const PrismParams& params, const NoiseModel& noise) {
  const std::size_t n = s.size();
  const Plane& plane = table.plane_sensor;
  const double cos_band = std::cos(params.band_min_tilt_rad);
  const double cos_flat = std::cos(table_params.max_normal_angle_rad);
  std::vector<std::uint8_t> candidate(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.valid[i] || table.is_table[i]) continue;
    const Eigen::Vector3d p = s.position[i].cast<double>();
    const double h = plane.SignedDistance(p);
    if (h > params.max_height_m) continue;
    const double tolerance = table_params.InlierDistance(s.range[i], noise);
    if (h < -tolerance) continue;
    if (h <= tolerance) {
      // In the table's band: the steep sides of objects, and flat patches that are not part of
      // the table (the bottom inside a pot); not the tilted normals where sides meet the table.
      if (!s.normal[i].allFinite()) continue;
      const double c = std::abs(s.normal[i].cast<double>().dot(plane.normal));
      if (c > cos_band && c < cos_flat) continue;
    }
    // Beyond the table's edge only what rises above the band: the steep face of the table's own
    // edge lies in the band there, and taken for an object's side it would join a box standing
    // at the front edge to the edge (SceneSegmenterTest.ABoxAtTheFrontEdgeIsNotJoinedToTheEdge).
    const double margin = h <= tolerance ? 0.0 : params.hull_margin_m;
    if (!InConvexPolygon(table.hull_uv, table.Project(p), margin)) continue;
    candidate[i] = 1;
  }
  return candidate;
}

// Stage 2a: the cell of every sample (organized: a block of the grid; unorganized: a cube, for
// candidates only).
std::vector<std::uint32_t> AssignCells(const SurfaceSamples& s,
                                       const std::vector<std::uint8_t>& candidate,
                                       const PieceParams& params) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> cell(n, 0);
  if (s.organized) {
    const int cells_per_row = (s.grid_width + params.cell_size - 1) / params.cell_size;
    for (std::size_t i = 0; i < n; ++i) {
      const int r = static_cast<int>(i) / s.grid_width, c = static_cast<int>(i) % s.grid_width;
      cell[i] =
          static_cast<std::uint32_t>((r / params.cell_size) * cells_per_row + c / params.cell_size);
    }
  } else {
    std::unordered_map<std::uint64_t, std::uint32_t> cell_id;
    for (std::size_t i = 0; i < n; ++i) {
      if (!candidate[i]) continue;
      const auto q = [&](float v) {
        return static_cast<std::uint64_t>(
            std::clamp(std::floor(v / params.cell_size_m) + (1 << 20), 0.0, double((1 << 21) - 1)));
      };
      const std::uint64_t key =
          (q(s.position[i].x()) << 42) | (q(s.position[i].y()) << 21) | q(s.position[i].z());
      cell[i] = cell_id.emplace(key, static_cast<std::uint32_t>(cell_id.size())).first->second;
    }
  }
  return cell;
}

// Stage 2b: pieces, the connected, smooth parts of the cells; piece_of_sample gets each
// candidate's piece (-1 elsewhere).
std::vector<Piece> BuildPieces(const SurfaceSamples& s, const std::vector<std::uint8_t>& candidate,
                               const std::vector<std::uint32_t>& cell, const PieceParams& params,
                               std::vector<std::int32_t>& piece_of_sample) {
  const std::size_t n = s.size();
  const float cos_piece = static_cast<float>(std::cos(params.max_normal_angle_rad));
  UnionFind piece_sets(n);
  for (const auto& e : s.edges) {
    const std::uint32_t a = e[0], b = e[1];
    if (!candidate[a] || !candidate[b] || cell[a] != cell[b]) continue;
    if (s.normal[a].allFinite() && s.normal[b].allFinite() &&
        s.normal[a].dot(s.normal[b]) < cos_piece) {
      continue;
    }
    piece_sets.Unite(a, b);
  }
  piece_of_sample.assign(n, -1);
  std::vector<Piece> pieces;
  {
    std::vector<std::int32_t> piece_of_root(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      if (!candidate[i]) continue;
      const std::uint32_t root = piece_sets.Find(static_cast<std::uint32_t>(i));
      if (piece_of_root[root] < 0) {
        piece_of_root[root] = static_cast<std::int32_t>(pieces.size());
        pieces.emplace_back();
      }
      const std::int32_t k = piece_of_root[root];
      piece_of_sample[i] = k;
      Piece& piece = pieces[k];
      piece.position_sum += s.position[i].cast<double>();
      if (s.normal[i].allFinite()) piece.normal_sum += s.normal[i].cast<double>();
      ++piece.samples;
      piece.points += s.point_count[i];
    }
  }
  for (Piece& piece : pieces) {
    piece.centroid = piece.position_sum / piece.samples;
    const double len = piece.normal_sum.norm();
    piece.has_normal = len > 0.0;
    if (piece.has_normal) piece.normal = piece.normal_sum / len;
  }
  return pieces;
}

// Stage 2c: piece adjacency, weighted by the length of the common boundary.
PairCounts PieceAdjacency(const SurfaceSamples& s,
                          const std::vector<std::int32_t>& piece_of_sample) {
  PairCounts piece_pairs;
  for (const auto& e : s.edges) {
    const std::int32_t a = piece_of_sample[e[0]], b = piece_of_sample[e[1]];
    if (a < 0 || b < 0 || a == b) continue;
    piece_pairs.emplace_back(PairKey(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)),
                             1);
  }
  return MergePairs(std::move(piece_pairs));
}

// Stage 3a, LCCP: join pieces over convex (or flat) connections. Pieces of one or two samples
// have no reliable centroid or normal and follow their best-connected neighbour instead.
void JoinConvexPieces(const std::vector<Piece>& pieces, const PairCounts& piece_adjacency,
                      const ConvexityParams& params, UnionFind& segments) {
  constexpr std::uint32_t kTinyPiece = 3;
  std::vector<std::uint32_t> best_neighbour(pieces.size(), 0);
  std::vector<std::uint32_t> best_boundary(pieces.size(), 0);
  for (const auto& [key, count] : piece_adjacency) {
    const auto a = static_cast<std::uint32_t>(key >> 32);
    const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
    const bool tiny_a = pieces[a].samples < kTinyPiece, tiny_b = pieces[b].samples < kTinyPiece;
    if (!tiny_a && !tiny_b) {
      if (Joinable(pieces[a], pieces[b], params)) segments.Unite(a, b);
      continue;
    }
    // Prefer a non-tiny neighbour: weight non-tiny boundaries up.
    const std::uint32_t wa = count * (tiny_b ? 1 : 1000), wb = count * (tiny_a ? 1 : 1000);
    if (tiny_a && wa > best_boundary[a]) {
      best_boundary[a] = wa;
      best_neighbour[a] = b;
    }
    if (tiny_b && wb > best_boundary[b]) {
      best_boundary[b] = wb;
      best_neighbour[b] = a;
    }
  }
  for (std::uint32_t k = 0; k < pieces.size(); ++k) {
    if (pieces[k].samples < kTinyPiece && best_boundary[k] > 0) {
      segments.Unite(k, best_neighbour[k]);
    }
  }
}

// Stage 3b: small segments join the neighbour they share the longest boundary with.
void AbsorbSmallSegments(const std::vector<Piece>& pieces, const PairCounts& piece_adjacency,
                         const ConvexityParams& params, UnionFind& segments) {
  const auto segment_points = [&]() {
    std::vector<std::uint32_t> points(pieces.size(), 0);
    for (std::uint32_t k = 0; k < pieces.size(); ++k) points[segments.Find(k)] += pieces[k].points;
    return points;
  };
  for (int round = 0; round < 3; ++round) {
    const std::vector<std::uint32_t> points = segment_points();
    PairCounts segment_pairs;
    for (const auto& [key, count] : piece_adjacency) {
      const std::uint32_t a = segments.Find(static_cast<std::uint32_t>(key >> 32));
      const std::uint32_t b = segments.Find(static_cast<std::uint32_t>(key & 0xffffffffu));
      if (a != b) segment_pairs.emplace_back(PairKey(a, b), count);
    }
    const PairCounts boundary = MergePairs(std::move(segment_pairs));
    std::vector<std::uint32_t> target(pieces.size(), 0), target_boundary(pieces.size(), 0);
    for (const auto& [key, count] : boundary) {
      const auto a = static_cast<std::uint32_t>(key >> 32);
      const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
      if (points[a] < static_cast<std::uint32_t>(params.min_segment_points) &&
          count > target_boundary[a]) {
        target_boundary[a] = count;
        target[a] = b;
      }
      if (points[b] < static_cast<std::uint32_t>(params.min_segment_points) &&
          count > target_boundary[b]) {
        target_boundary[b] = count;
        target[b] = a;
      }
    }
    bool changed = false;
    for (std::uint32_t k = 0; k < pieces.size(); ++k) {
      if (target_boundary[k] > 0) {
        segments.Unite(k, target[k]);
        changed = true;
      }
    }
    if (!changed) break;
  }
}

// Dense segment ids per piece (0..count-1, in piece order); returns the count.
std::size_t DenseSegmentIds(std::size_t piece_count, UnionFind& segments,
                            std::vector<std::int32_t>& segment_of_piece) {
  segment_of_piece.assign(piece_count, -1);
  std::size_t segment_count = 0;
  std::vector<std::int32_t> id_of_root(piece_count, -1);
  for (std::uint32_t k = 0; k < piece_count; ++k) {
    const std::uint32_t root = segments.Find(k);
    if (id_of_root[root] < 0) id_of_root[root] = static_cast<std::int32_t>(segment_count++);
    segment_of_piece[k] = id_of_root[root];
  }
  return segment_count;
}

// Segment adjacency from the pieces', weighted by the length of the common boundary.
PairCounts SegmentAdjacency(const PairCounts& piece_adjacency,
                            const std::vector<std::int32_t>& segment_of_piece) {
  PairCounts segment_pairs;
  for (const auto& [key, count] : piece_adjacency) {
    const std::int32_t a = segment_of_piece[key >> 32];
    const std::int32_t b = segment_of_piece[key & 0xffffffffu];
    if (a != b) {
      segment_pairs.emplace_back(
          PairKey(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)), count);
    }
  }
  return MergePairs(std::move(segment_pairs));
}

// Stage 5: objects are the groups with enough points that rise above the table (not a patch of
// table seen through a handle), numbered by decreasing size into id_of_sample; returns how many.
std::size_t NumberObjects(const SurfaceSamples& s, const Plane& plane,
                          const std::vector<std::int32_t>& group_of_sample,
                          const ObjectFilterParams& params,
                          std::vector<std::int32_t>& id_of_sample) {
  const std::size_t n = s.size();
  std::vector<std::uint64_t> points(n, 0);
  std::vector<std::uint32_t> samples_in(n, 0), samples_above(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t g = group_of_sample[i];
    if (g < 0) continue;
    points[g] += s.point_count[i];
    ++samples_in[g];
    if (plane.SignedDistance(s.position[i].cast<double>()) > params.min_height_m) {
      ++samples_above[g];
    }
  }
  std::vector<std::int32_t> order;
  for (std::size_t g = 0; g < n; ++g) {
    if (points[g] > 0 && points[g] >= static_cast<std::uint64_t>(params.min_points) &&
        samples_above[g] >= std::max(3.0, 0.02 * samples_in[g])) {
      order.push_back(static_cast<std::int32_t>(g));
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int32_t a, std::int32_t b) { return points[a] > points[b]; });
  std::vector<std::int32_t> id_of_group(n, -1);
  for (std::size_t k = 0; k < order.size(); ++k)
    id_of_group[order[k]] = static_cast<std::int32_t>(k);
  id_of_sample.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (group_of_sample[i] >= 0) id_of_sample[i] = id_of_group[group_of_sample[i]];
  }
  return order.size();
}

}  // namespace

void ObjectSegmenterParams::Validate() const {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("ObjectSegmenterParams: " + what);
  };
  if (!(prism.max_height_m > 0.0) || !(prism.hull_margin_m >= 0.0) ||
      !std::isfinite(prism.max_height_m)) {
    bad("prism.max_height_m must be > 0 and prism.hull_margin_m >= 0");
  }
  if (!(prism.band_min_tilt_rad >= 0.0 && prism.band_min_tilt_rad <= M_PI)) {
    bad("prism.band_min_tilt_rad must be in [0, pi]");
  }
  if (pieces.cell_size < 1 || !(pieces.cell_size_m > 0.0)) {
    bad("pieces.cell_size >= 1 and pieces.cell_size_m > 0 required");
  }
  if (!(pieces.max_normal_angle_rad > 0.0) || !(convexity.concavity_tolerance_rad >= 0.0)) {
    bad("pieces.max_normal_angle_rad > 0 and convexity.concavity_tolerance_rad >= 0 required");
  }
  if (convexity.min_segment_points < 0 || filter.min_points < 0) {
    bad("point counts must be >= 0");
  }
  if (!(occlusion.min_colour_similarity >= 0.0 && occlusion.min_colour_similarity <= 1.0) ||
      !(occlusion.max_union_rms_ratio > 0.0) || !(occlusion.union_rms_slack_m >= 0.0) ||
      !(occlusion.max_union_normal_angle_rad >= 0.0) || !(occlusion.occluder_margin_m >= 0.0) ||
      !(occlusion.max_gap_fraction >= 0.0)) {
    bad("occlusion parameters out of range");
  }
}

ObjectSamples SegmentObjectsInSamples(const SurfaceSamples& s, const TableSamples& table,
                                      const TableFinderParams& table_params,
                                      const ObjectSegmenterParams& params,
                                      const NoiseModel& noise) {
  params.Validate();
  if (table.is_table.size() != s.size()) {
    throw std::invalid_argument("SegmentObjectsInSamples: the table was found in other samples");
  }
  const std::size_t n = s.size();
  const Plane& plane = table.plane_sensor;
  ObjectSamples out;
  out.object_of_sample.assign(n, -1);

  const std::vector<std::uint8_t> candidate =
      SelectCandidates(s, table, table_params, params.prism, noise);

  const std::vector<std::uint32_t> cell = AssignCells(s, candidate, params.pieces);
  std::vector<std::int32_t> piece_of_sample;
  const std::vector<Piece> pieces = BuildPieces(s, candidate, cell, params.pieces, piece_of_sample);
  out.pieces = pieces.size();
  const PairCounts piece_adjacency = PieceAdjacency(s, piece_of_sample);

  UnionFind segments(pieces.size());
  JoinConvexPieces(pieces, piece_adjacency, params.convexity, segments);
  AbsorbSmallSegments(pieces, piece_adjacency, params.convexity, segments);

  std::vector<std::int32_t> segment_of_piece;
  const std::size_t segment_count = DenseSegmentIds(pieces.size(), segments, segment_of_piece);
  out.convex_segments = segment_count;
  std::vector<std::int32_t> segment_of_sample(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (piece_of_sample[i] >= 0) segment_of_sample[i] = segment_of_piece[piece_of_sample[i]];
  }

  // The parts: the convex segments before the joins.
  const std::vector<std::int32_t> part_segment_of_sample =
      params.report_parts ? segment_of_sample : std::vector<std::int32_t>{};

  // Stage 4: segments of one object that no convex connection joins.
  if (segment_count > 1) {
    const PairCounts segment_adjacency = SegmentAdjacency(piece_adjacency, segment_of_piece);
    SegmentJoiner joiner(s, table, params, segment_of_sample, segment_count);
    std::tie(out.occlusion_joins, out.container_joins) = joiner.Run(segment_adjacency);
    out.appendage_joins = joiner.appendage_joins_;
  }

  // Stage 5: the objects, and the parts when asked for, by the same rules.
  const std::size_t objects =
      NumberObjects(s, plane, segment_of_sample, params.filter, out.object_of_sample);
  if (params.report_parts) {
    out.part_count =
        NumberObjects(s, plane, part_segment_of_sample, params.filter, out.part_of_sample);
  }
  out.count = objects;
  return out;
}

}  // namespace pickplace::segmentation
