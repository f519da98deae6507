#pragma once

#include <string>

#include "executive/profile.h"
#include "pipeline/perception.h"
#include "worldmodel/collision_map.h"
#include "worldmodel/point_cloud.h"

namespace pickplace::executive {

/// The world model of a perception result as the JSON document `process` writes (world.json:
/// table, cabinet parts, horizontal planes, objects, collision map sizes, notes, timings), in
/// base_link. `source` names where the clouds came from; with `profile`, also the parameter
/// profile the world was perceived with.
std::string WorldJson(const pipeline::PerceptionResult& result, const std::string& source,
                      const Profile* profile = nullptr);

/// Writes the collision map as a labelled PCD (PointXYZL in base_link, label = layer 1/2/3, known
/// objects sampled every centimetre on their surfaces). Throws drivers::PcdError when the file
/// cannot be written.
void WriteCollisionMapPcd(const worldmodel::CollisionMap& map, const std::string& path);

/// Writes everything `process` writes into the folder `out` (which must exist): world.json,
/// collision_map.pcd, laser.bt, collision_map.png and known_objects.png (the known objects over
/// `stereo`, the last stereo cloud). Throws std::runtime_error (or a subclass) naming the file
/// that cannot be written. world.json records `profile` when given.
void WriteWorldOutputs(const pipeline::PerceptionResult& result,
                       const worldmodel::PointCloud& stereo, const std::string& source,
                       const std::string& out, const Profile* profile = nullptr);

}  // namespace pickplace::executive
