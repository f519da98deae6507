#pragma once

// Success judged against the simulator's true scene, which the planner never reads: which true
// object each perceived id stands for, whether the goal's In/KIn fluents hold there, and which of
// the true robot's contacts were allowed.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "executive/task_outcome.h"
#include "planning/hpn/fluent.h"
#include "worldmodel/region.h"
#include "worldmodel/scene.h"

namespace pickplace::executive {

/// The centre of the true object `id` in base_link.
Eigen::Vector3d TrueCentreInBase(const worldmodel::Scene& truth, const std::string& id);

/// The true movable object nearest a perceived position (base_link), within `max_m`; "" when
/// none is that near.
std::string NearestTrueObject(const worldmodel::Scene& truth, const Eigen::Vector3d& p_base,
                              double max_m = 0.06);

/// The solid a true object rests on (the highest top surface under its centre, at its bottom);
/// "" when none.
std::string TrueSupportOf(const worldmodel::Scene& truth, const std::string& id);

/// Every fluent of the goal checked against the true scene: In/KIn through `true_of` (planner id
/// to true object), the region in `regions` (base_link), strict or overlapping as the fluent
/// says, and never while the true robot still holds the object (`held`). Other fluents are
/// reported as checked in the final world model only. `*holds` is whether every checked one held.
std::vector<TruthFluent> CheckGoalInTruth(const std::vector<planning::hpn::Fluent>& fluents,
                                          const std::vector<worldmodel::Region>& regions,
                                          const worldmodel::Scene& truth,
                                          const std::map<std::string, std::string>& true_of,
                                          const std::optional<std::string>& held, bool* holds);

/// Classifies every contact of the true robot in `records` (handled_true[i]: the true object
/// primitive i handled): contacts with the handled object, with the object just set down as the
/// fingers leave it, and of the held object with its support (at most 2 cm deep) while placing
/// are allowed; any other is forbidden, and counted as with a fixed solid when it hit the table,
/// a cabinet part or a fixed object. Fills out->collisions, forbidden_collisions and
/// collisions_with_fixed.
void ClassifyCollisions(const std::vector<PrimitiveRecord>& records,
                        const std::vector<std::string>& handled_true,
                        const worldmodel::Scene& truth, TaskOutcome* out);

}  // namespace pickplace::executive
