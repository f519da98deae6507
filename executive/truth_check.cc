#include "executive/truth_check.h"

#include <cmath>
#include <set>

#include "planning/pickplace/domain.h"
#include "planning/pickplace/fluents.h"
#include "worldmodel/overlap.h"
#include "worldmodel/pose.h"
#include "worldmodel/world_from_scene.h"

namespace pickplace::executive {

namespace pp = planning::pickplace;

Eigen::Vector3d TrueCentreInBase(const worldmodel::Scene& truth, const std::string& id) {
  return worldmodel::BaseLinkPose(truth.robot).inverse() *
         worldmodel::PoseOf(truth.FindObject(id)->shape).translation();
}

std::string NearestTrueObject(const worldmodel::Scene& truth, const Eigen::Vector3d& p_base,
                              double max_m) {
  std::string best;
  double best_d = max_m;
  for (const auto& o : truth.objects) {
    if (!o.movable) continue;
    const double d = (TrueCentreInBase(truth, o.id) - p_base).norm();
    if (d < best_d) {
      best_d = d;
      best = o.id;
    }
  }
  return best;
}

std::string TrueSupportOf(const worldmodel::Scene& truth, const std::string& id) {
  const worldmodel::SceneObject* o = truth.FindObject(id);
  if (!o) return "";
  const double bottom = worldmodel::Support(o->shape, -Eigen::Vector3d::UnitZ()).z();
  const Eigen::Vector3d c = worldmodel::PoseOf(o->shape).translation();
  std::string best;
  double best_top = -1;
  for (const auto& s : worldmodel::SceneSolids(truth)) {
    if (s.id == id) continue;
    const double top = worldmodel::Support(s.shape, Eigen::Vector3d::UnitZ()).z();
    if (std::abs(top - bottom) > 0.02 || top < best_top) continue;
    if (worldmodel::Contains(s.shape, Eigen::Vector3d(c.x(), c.y(), top - 1e-4))) {
      best_top = top;
      best = s.id;
    }
  }
  return best;
}

std::vector<TruthFluent> CheckGoalInTruth(const std::vector<planning::hpn::Fluent>& fluents,
                                          const std::vector<worldmodel::Region>& regions,
                                          const worldmodel::Scene& truth,
                                          const std::map<std::string, std::string>& true_of,
                                          const std::optional<std::string>& held, bool* holds) {
  std::vector<TruthFluent> out;
  bool truth_holds = true;
  for (const auto& f : fluents) {
    TruthFluent t;
    t.fluent = f.Name();
    const pp::InFluent* in = f.As<pp::InFluent>();
    const pp::KInFluent* kin = f.As<pp::KInFluent>();
    if (in || kin) {
      t.object = in ? in->object() : kin->object();
      t.region = in ? in->region().name() : kin->region().name();
      const bool strict = in ? in->strict() : kin->strict();
      const auto it = true_of.find(t.object);
      const worldmodel::Region* region = nullptr;
      for (const auto& r : regions) {
        if (r.name == t.region) region = &r;
      }
      t.checked = true;
      if (it == true_of.end() || !region) {
        t.holds = false;
        t.note = "no true object for " + t.object;
      } else {
        t.true_object = it->second;
        const worldmodel::Shape shape =
            worldmodel::TransformShape(truth.FindObject(t.true_object)->shape,
                                       worldmodel::BaseLinkPose(truth.robot).inverse());
        t.holds = strict ? worldmodel::ContainedIn(shape, region->box)
                         : worldmodel::Overlaps(shape, worldmodel::Shape(region->box));
        if (held && *held == t.true_object) {
          t.holds = false;
          t.note = "still held";
        }
      }
      if (!t.holds) truth_holds = false;
    } else {
      t.note = "not an In/KIn fluent: checked in the final world model only";
    }
    out.push_back(t);
  }
  *holds = truth_holds;
  return out;
}

void ClassifyCollisions(const std::vector<PrimitiveRecord>& records,
                        const std::vector<std::string>& handled_true,
                        const worldmodel::Scene& truth, TaskOutcome* out) {
  // The solids that never move: the table, the cabinet's parts, fixed objects (books).
  std::set<std::string> fixed_solids;
  for (const auto& s : worldmodel::SceneSolids(truth)) {
    const worldmodel::SceneObject* o = truth.FindObject(s.id);
    if (o == nullptr || !o->movable) fixed_solids.insert(s.id);
  }
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::string handled = i < handled_true.size() ? handled_true[i] : "";
    const std::string support =
        handled.empty() ? "" : TrueSupportOf(truth, handled);  // where it ended
    for (const auto& c : records[i].contacts) {
      ClassifiedCollision col{static_cast<int>(i) + 1, c, false, false, ""};
      // What the last arm primitive before this one let go of (looks may come between).
      std::string released_before;
      for (std::size_t j = i; j-- > 0;) {
        if (records[j].name != pp::kPlacePrimitive && records[j].name != pp::kPickPrimitive) {
          continue;
        }
        if (records[j].name == pp::kPlacePrimitive && j < handled_true.size()) {
          released_before = handled_true[j];
        }
        break;
      }
      if (!handled.empty() && c.hit == handled) {
        col.allowed = true;
        col.why = "the handled object";
      } else if (c.step == "depart" && c.part == "gripper" && !released_before.empty() &&
                 c.hit == released_before) {
        col.allowed = true;
        col.why = "the object just set down, the fingers leaving it";
      } else if (records[i].name == pp::kPlacePrimitive && c.part == "held" && c.hit == support &&
                 c.depth_m <= 0.02) {
        col.allowed = true;
        col.why = "the held object set on its support";
      }
      if (!col.allowed) {
        ++out->forbidden_collisions;
        col.with_fixed = fixed_solids.count(c.hit) > 0;
        if (col.with_fixed) ++out->collisions_with_fixed;
      }
      out->collisions.push_back(col);
    }
  }
}

}  // namespace pickplace::executive
