#include "executive/fault_events.h"

#include <array>

#include "worldmodel/robot/pr2_model.h"

namespace pickplace::executive {

namespace pm = planning::motion;

std::optional<std::string> RouteThroughFixedSolid(
    const pm::CollisionChecker& checker, const pm::RobotState& arm,
    const std::set<std::string>& movable,
    const std::function<bool(const worldmodel::ArmJoints&, const worldmodel::ArmJoints&)>&
        truly_in_fixed,
    pm::ArmMotion* motion) {
  const auto& limits = worldmodel::Pr2RightArmJoints();
  for (auto& seg : motion->segments) {
    if (seg.name != "move" || seg.path.size() < 2) continue;
    pm::RobotState state = arm;
    if (!seg.holding) state.held.reset();
    const std::size_t n = seg.path.size();
    // Waypoints from the middle outwards; bends of the shoulder lift (down), the elbow and the
    // shoulder pan.
    std::vector<std::size_t> order;
    for (std::size_t d = 0; d < n; ++d) {
      const std::size_t mid = n / 2;
      if (mid + d < n) order.push_back(mid + d);
      if (d > 0 && d <= mid) order.push_back(mid - d);
    }
    const std::vector<std::array<double, 3>> bends = {
        {0.4, 0, 0},   {0.6, 0, 0},     {0.8, 0, 0},      {1.0, 0, 0},     {0.6, 0.6, 0},
        {0.8, 0.8, 0}, {0.6, 0.6, 0.4}, {0.6, 0.6, -0.4}, {1.0, 1.0, 0.5}, {1.0, 1.0, -0.5},
        {1.2, 0, 0},   {1.2, 1.2, 0},   {1.2, 1.2, 0.5},  {1.2, 1.2, -0.5}};
    for (std::size_t i : order) {
      for (const auto& b : bends) {
        worldmodel::ArmJoints q = seg.path[i];
        q[1] += b[0];  // shoulder lift: down
        q[3] += b[1];  // elbow flex: straighter
        q[0] += b[2];  // shoulder pan
        bool within = true;
        for (int j = 0; j < 7; ++j) within = within && worldmodel::WithinLimits(limits[j], q[j]);
        if (!within) continue;
        pm::RobotState at = state;
        at.q = q;
        std::string fixed;
        for (const auto& c : checker.Contacts(at)) {
          if (c.self || c.hit.layer != worldmodel::CollisionLayer::kKnownObjects) continue;
          if (movable.count(c.hit.object_id) || c.hit.object_id.empty()) continue;
          if (state.held && c.hit.object_id == state.held->id) continue;
          fixed = c.hit.object_id;
          break;
        }
        if (fixed.empty()) continue;
        // Deeper in: the first touch may be the padding only, and the bent move should reach
        // into the solid itself.
        worldmodel::ArmJoints deeper = q;
        deeper[1] += 0.5 * b[0];
        deeper[3] += 0.5 * b[1];
        bool deeper_within = true;
        for (int j = 0; j < 7; ++j) {
          deeper_within = deeper_within && worldmodel::WithinLimits(limits[j], deeper[j]);
        }
        if (deeper_within) q = deeper;
        // The simulated fault must be real: the bent waypoint in a fixed solid of the true
        // world too, not only in the model's (a perceived table may reach lower than the true
        // top).
        if (!truly_in_fixed(seg.path[i], q)) continue;
        seg.path.insert(seg.path.begin() + static_cast<long>(i) + 1, q);
        return "the " + seg.name + " was routed through " + fixed + " after waypoint " +
               std::to_string(i) + " of " + std::to_string(n);
      }
    }
  }
  return std::nullopt;
}

std::vector<FaultEvent> AccountFaults(const std::vector<drivers::sim::FiredFault>& fired,
                                      const FaultTimeline& timeline,
                                      const std::vector<FaultEvent>& planner_faults,
                                      const std::vector<PrimitiveRecord>& records,
                                      const std::string& hpn_status) {
  std::vector<FaultEvent> faults;
  // The faults: the robot's, each placed in the primitive it fired in, and the planner's.
  for (std::size_t j = 0; j < fired.size(); ++j) {
    const auto& f = fired[j];
    FaultEvent e;
    e.kind = drivers::sim::SimFaultName(f.kind);
    e.count = f.count;
    e.detail = f.detail;
    if (j < timeline.at_start) {
      e.primitive = 0;
    } else if (j >= timeline.before_final) {
      e.primitive = -1;
    } else {
      for (std::size_t i = 0; i < timeline.after.size(); ++i) {
        if (j < timeline.after[i]) {
          e.primitive = static_cast<int>(i) + 1;
          break;
        }
      }
    }
    faults.push_back(e);
  }
  faults.insert(faults.end(), planner_faults.begin(), planner_faults.end());
  for (auto& e : faults) {
    if (e.primitive == 0) {
      e.during = "start scan";
    } else if (e.primitive < 0) {
      e.during = "final scan";
    } else if (e.primitive <= static_cast<int>(records.size())) {
      e.during = Describe(records[e.primitive - 1]);
    }
    // How it was handled: what the runner did (its notes and the primitive's outcome), and what
    // HPN did next.
    std::string h;
    if (e.primitive > 0 && e.primitive <= static_cast<int>(records.size())) {
      const PrimitiveRecord& r = records[e.primitive - 1];
      for (const auto& n : r.notes) h += (h.empty() ? "" : "; ") + n;
      if (e.kind == "colliding_path") {
        h += std::string(h.empty() ? "" : "; ") +
             (r.gate_rejected ? "the safety gate refused it" : "the safety gate let it through");
      }
      h += std::string(h.empty() ? "" : "; ") +
           (r.success ? "the primitive succeeded" : "the primitive failed: " + Clip(r.message));
      if (!r.success) {
        h += e.primitive < static_cast<int>(records.size())
                 ? "; HPN's execution monitoring went on from the world perceived after it"
                 : "; no primitive ran after it (" + hpn_status + ")";
      }
    } else if (e.kind == "missing_sweep") {
      h = e.primitive == 0 ? "the first world model has no laser layer; the plan scans again"
                           : "the final world model keeps the previous sweep";
    } else if (e.kind == "stereo_hole") {
      h = e.primitive == 0 ? "objects in the hole are unseen at the start; later looks see them"
                           : "objects in the hole remembered in the final world model";
    }
    e.handled = h;
  }
  return faults;
}

}  // namespace pickplace::executive
