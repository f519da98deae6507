#include "executive/reports.h"

#include "executive/robot_executor.h"
#include "planning/pickplace/domain_world.h"

namespace pickplace::executive {

namespace hpn = planning::hpn;
namespace pp = planning::pickplace;

void WritePrimitiveRecord(JsonWriter& j, const PrimitiveRecord& r,
                          const hpn::ExecutedPrimitive* executed, const std::string& true_object) {
  j.BeginObject();
  j.Value("name", ShortName(r.name));
  if (!r.args.empty()) j.Value("object", r.args[0]);
  if (r.name == pp::kPlacePrimitive && r.args.size() > 1) j.Value("region", r.args[1]);
  if (executed) {
    j.Value("step", executed->primitive.Describe());
    j.Value("depth", executed->depth);
    j.Value("tree_node", executed->tree_node);
  }
  j.Value("success", r.success);
  if (!r.message.empty()) j.Value("message", r.message);
  if (!true_object.empty()) j.Value("true_object", true_object);
  if (r.arm_status != drivers::ArmStatus::kDone) {
    j.Value("arm_status", drivers::ArmStatusName(r.arm_status));
  }
  if (r.motion_corrupted) j.Value("motion_corrupted", true);
  if (r.gate_rejected) j.Value("gate_rejected", true);
  if (!r.notes.empty()) {
    j.BeginArray("notes");
    for (const auto& n : r.notes) j.Value(nullptr, n);
    j.EndArray();
  }
  j.Value("robot_time_s", r.robot_s);
  j.Value("perception_s", r.perception_s);
  j.EndObject();
}

void WriteFaultEvent(JsonWriter& j, const FaultEvent& f) {
  j.BeginObject();
  j.Value("kind", f.kind);
  j.Value("count", f.count);
  j.Value("primitive", f.primitive);
  j.Value("during", f.during);
  j.Value("detail", f.detail);
  j.Value("handled", f.handled);
  j.EndObject();
}

void WriteCollision(JsonWriter& j, const ClassifiedCollision& c) {
  j.BeginObject();
  j.Value("primitive", c.primitive);
  j.Value("step", c.contact.step);
  j.Value("part", c.contact.part);
  j.Value("link", c.contact.link);
  j.Value("hit", c.contact.hit);
  j.Value("depth_m", c.contact.depth_m);
  j.Value("samples", c.contact.samples);
  j.Value("allowed", c.allowed);
  if (c.with_fixed) j.Value("with_fixed", true);
  if (!c.why.empty()) j.Value("why", c.why);
  j.EndObject();
}

namespace {

void WriteHeader(JsonWriter& j, const TaskOutcome& o, const TaskReportContext& c) {
  const hpn::HpnResult& result = *c.result;
  j.Value("command", c.command);
  j.Value("success", o.success);
  if (!o.success) j.Value("reason", o.reason);
  j.Value("goal", c.goal_text);
  j.Value("order", c.order);
  j.BeginArray("placement_order");
  for (const auto& id : o.placement_order) j.Value(nullptr, id);
  j.EndArray();
  j.Value("scene", c.scene_name);
  j.Value("scene_file", c.scene_file);
  j.Value("seed", static_cast<long long>(c.seed));
  j.Value("hpn_status", hpn::HpnStatusName(result.status));
  if (!result.reason.empty()) j.Value("hpn_reason", result.reason);
}

void WriteExecution(JsonWriter& j, const TaskOutcome& o, const TaskReportContext& c) {
  const hpn::HpnResult& result = *c.result;
  j.BeginArray("primitives");
  for (std::size_t i = 0; i < o.records.size(); ++i) {
    WritePrimitiveRecord(j, o.records[i],
                         i < result.executed.size() ? &result.executed[i] : nullptr,
                         i < c.handled_true.size() ? c.handled_true[i] : "");
  }
  j.EndArray();
  j.BeginArray("replans");
  for (const auto& r : result.replans) {
    j.BeginObject();
    j.Value("reason", r.reason);
    j.Value("depth", r.depth);
    j.Value("goal", r.goal);
    j.Value("abstraction", r.abstraction);
    j.Value("tree_node", r.tree_node);
    j.EndObject();
  }
  j.EndArray();
  j.BeginArray("faults");
  for (const auto& f : o.faults) WriteFaultEvent(j, f);
  j.EndArray();
}

void WritePlanningTimes(JsonWriter& j, const TaskOutcome& o, const TaskReportContext& c) {
  const auto& st = c.result->stats;
  j.BeginObject("planning_time_s");
  j.Value("task", o.task_planning_s);
  j.Value("motion", o.motion_planning_s);
  j.Value("perception", o.perception_s);
  j.Value("total", o.task_planning_s + o.motion_planning_s + o.perception_s);
  j.EndObject();
  j.BeginObject("planning_time_notes");
  j.Value("task", "wall-clock time of HPN outside Executor::Execute, less the suggestors'");
  j.Value("motion",
          "wall-clock time inside the suggestors (grasps, pick/place motions, "
          "parking spaces, the collision checkers they build)");
  j.Value("perception", "wall-clock time of the perception updates (and id keeping)");
  j.EndObject();
  j.Value("planning_cpu_s", st.search.cpu_time_s);
  // Everything planning costs: HPN outside execution (the monitor's checks too) and perception.
  j.Value("planning_cpu_total_s", st.planning_cpu_s + c.executor->runner().perception_cpu_s());
  j.BeginObject("planning_cpu_split_s");
  j.Value("hpn_outside_execution", st.planning_cpu_s);
  j.Value("perception", c.executor->runner().perception_cpu_s());
  j.EndObject();
}

void WriteTruth(JsonWriter& j, const TaskOutcome& o) {
  j.BeginObject("truth");
  j.Value("checked_against", "the simulator's true scene (the planner never reads it)");
  j.Value("goal_holds", o.truth_holds);
  j.BeginArray("fluents");
  for (const auto& t : o.truth) {
    j.BeginObject();
    j.Value("fluent", t.fluent);
    j.Value("checked", t.checked);
    if (t.checked) {
      j.Value("object", t.object);
      j.Value("true_object", t.true_object);
      j.Value("region", t.region);
      j.Value("holds", t.holds);
    }
    if (!t.note.empty()) j.Value("note", t.note);
    j.EndObject();
  }
  j.EndArray();
  j.Value("forbidden_collisions", o.forbidden_collisions);
  j.Value("collisions_with_fixed", o.collisions_with_fixed);
  j.BeginArray("collisions");
  for (const auto& col : o.collisions) WriteCollision(j, col);
  j.EndArray();
  j.EndObject();
}

void WriteStatistics(JsonWriter& j, const TaskReportContext& c) {
  const auto& st = c.result->stats;
  const pp::DomainStats& domain_stats = *c.domain_stats;
  j.BeginObject("statistics");
  j.Value("searches", st.search.searches);
  j.Value("expansions", st.search.expansions);
  j.Value("generated", st.search.generated);
  j.Value("suggestor_calls", st.search.suggestor_calls);
  j.Value("suggestor_cache_hits", st.search.suggestor_cache_hits);
  j.Value("candidates", st.search.candidates);
  j.Value("holds_evaluations", st.search.holds_evaluations);
  j.Value("holds_cache_hits", st.search.holds_cache_hits);
  j.Value("holds_time_s", st.search.holds_time_s);
  j.Value("refinements", st.refinements);
  j.Value("primitives", st.primitives);
  j.Value("skipped", st.skipped);
  j.Value("replans", st.replans);
  j.Value("replan_episodes", st.replan_episodes);
  j.Value("motions_planned", domain_stats.motions_planned);
  j.Value("motion_memo_hits", domain_stats.motion_memo_hits);
  j.Value("motions_failed", domain_stats.motions_failed);
  j.Value("picks_unfit_for_place", domain_stats.picks_unfit_for_place);
  j.Value("planners_built", domain_stats.planners_built);
  j.Value("swept_overlaps_computed", c.executor->swept_overlaps_computed());
  j.Value("swept_overlaps_cached", c.executor->swept_overlaps_cached());
  j.Value("motion_cpu_s", domain_stats.motion_cpu_s);
  j.Value("planner_build_cpu_s", domain_stats.planner_build_cpu_s);
  j.Value("parking_cpu_s", domain_stats.parking_cpu_s);
  j.Value("perception_updates", c.executor->runner().perception_updates());
  j.EndObject();
  j.BeginArray("motion_log");
  for (const auto& line : domain_stats.log) j.Value(nullptr, line);
  j.EndArray();
}

void WriteOutputs(JsonWriter& j, const TaskReportContext& c) {
  j.BeginObject("outputs");
  j.Value("plan_tree_dot", c.plan_tree ? "plan_tree.dot" : "");
  j.Value("plan_tree_svg", c.plan_tree && c.svg_ok ? "plan_tree.svg" : "");
  if (c.plan_tree && !c.svg_ok) j.Value("plan_tree_svg_error", c.svg_error);
  j.Value("before", c.world_outputs ? "before/" : "");
  j.Value("after", c.world_outputs ? "after/" : "");
  j.Value("animation", c.animation ? "execution.gif" : "");
  if (c.animation) j.Value("animation_frames", c.animation_frames);
  j.EndObject();
}

}  // namespace

std::string TaskReportJson(const TaskOutcome& o, const TaskReportContext& c) {
  JsonWriter j;
  j.BeginObject();
  WriteHeader(j, o, c);
  WriteExecution(j, o, c);
  WritePlanningTimes(j, o, c);
  WriteTruth(j, o);
  j.BeginObject("final_world");
  j.Value("goal_holds", c.final_goal_holds);
  j.Value("describe", c.executor->world().Describe());
  j.EndObject();
  WriteStatistics(j, c);
  if (c.profile) WriteProfileJson(j, "profile", *c.profile);
  j.Value("execution_time_s", c.result->stats.execution_time_s);
  j.Value("robot_time_s", o.robot_s);
  j.Value("wall_time_s", o.wall_s);
  j.Value("cpu_time_s", o.cpu_s);
  WriteOutputs(j, c);
  j.EndObject();
  return j.str();
}

}  // namespace pickplace::executive

namespace pickplace::executive {

void WriteTrialRecord(JsonWriter& records, const TrialResult& result, const TrialsConfig& config) {
  const TaskOutcome& o = result.outcome;
  const Variation& v = result.run.variation;
  records.BeginObject();
  records.Value("run", static_cast<long long>(result.run.index));
  records.Value("seed", static_cast<long long>(result.run.seed));
  records.Value("order", result.run.task.order);
  records.Value("success", o.success);
  if (!o.success) records.Value("reason", o.reason);
  records.BeginObject("variation");
  records.BeginArray("objects");
  for (const auto& ov : v.objects) {
    records.BeginObject();
    records.Value("id", ov.id);
    records.Value("region", ov.region);
    records.Value("dx_m", ov.dx_m);
    records.Value("dy_m", ov.dy_m);
    records.Value("dyaw_rad", ov.dyaw_rad);
    records.Value("draws", ov.draws);
    records.EndObject();
  }
  records.EndArray();
  records.Value("stereo_noise_scale", v.stereo_noise_scale);
  records.Value("laser_noise_scale", v.laser_noise_scale);
  records.Value("stray_fraction", v.stray_fraction);
  records.Value("settle_error_m", v.settle_error_m);
  records.EndObject();
  records.BeginObject("faults_scheduled");
  for (const auto& [kind, k] : result.run.scheduled) records.Value(kind.c_str(), k);
  records.EndObject();
  records.BeginArray("faults");
  for (const auto& e : o.faults) {
    records.BeginObject();
    records.Value("kind", e.kind);
    records.Value("count", e.count);
    records.Value("during", e.during);
    records.Value("detail", e.detail);
    records.Value("handled", e.handled);
    records.Value("recovered", o.success);
    records.EndObject();
  }
  records.EndArray();
  records.Value("primitives", o.records.size());
  records.BeginArray("replans");
  for (const auto& r : o.replans) {
    records.BeginObject();
    records.Value("depth", r.depth);
    records.Value("reason", r.reason);
    records.EndObject();
  }
  records.EndArray();
  records.Value("collisions_with_fixed", o.collisions_with_fixed);
  records.BeginArray("fixed_collisions");
  for (const auto& c : o.collisions) {
    if (!c.with_fixed) continue;
    records.BeginObject();
    records.Value("primitive", c.primitive);
    records.Value("step", c.contact.step);
    records.Value("part", c.contact.part);
    records.Value("hit", c.contact.hit);
    records.Value("depth_m", c.contact.depth_m);
    records.EndObject();
  }
  records.EndArray();
  records.Value("forbidden_collisions", o.forbidden_collisions);
  records.Value("planning_cpu_s", o.planning_cpu_s);
  records.Value("planning_cpu_total_s", o.planning_cpu_total_s);
  records.Value("planning_s", o.task_planning_s + o.motion_planning_s + o.perception_s);
  records.Value("robot_time_s", o.robot_s);
  records.Value("wall_time_s", o.wall_s);
  if (config.keep_runs && result.error.empty()) {
    records.Value("report", result.run.dir + "/report.json");
  }
  records.EndObject();
}

namespace {

void WriteTrialsSettings(JsonWriter& j, const TrialsConfig& config) {
  j.BeginObject("settings");
  j.Value("order", config.order);
  j.BeginArray("faults_enabled");
  for (const auto& k : config.faults) j.Value(nullptr, k);
  j.EndArray();
  j.Value("fault_rate", config.fault_rate);
  j.Value("max_replans", config.profile.hpn.max_replans);
  j.Value("max_shift_m", config.max_shift_m);
  j.Value("max_yaw_rad", config.max_yaw_rad);
  j.Value("max_settle_error_m", config.max_settle_error_m);
  j.Value("safety_gate", config.safety_gate);
  j.Value("note",
          "a fault counts as fired once per run however often; recovered: it fired and the run "
          "still reached the goal. Every run draws its variation, faults and motion planners' "
          "seeds from its own seed, so 'pickplace trials --first K --runs 1' repeats run K of a "
          "longer series");
  j.EndObject();
}

}  // namespace

std::string TrialsJson(const TrialsConfig& config, const TrialsSummary& s,
                       const std::vector<TrialResult>& results) {
  const double runs = static_cast<double>(config.runs);
  JsonWriter j;
  j.BeginObject();
  j.Value("command", "trials");
  j.Value("scene", config.base.name);
  j.Value("scene_file", config.scene_path);
  j.Value("goal", config.goal_text);
  j.Value("seed", static_cast<long long>(config.seed));
  j.Value("runs", static_cast<long long>(config.runs));
  j.Value("successes", s.successes);
  j.Value("success_rate", static_cast<double>(s.successes) / runs);
  j.Value("collisions_with_fixed", s.collisions_with_fixed);
  j.Value("collisions_with_fixed_means",
          "contacts of the true robot (arm, gripper, held object) with a non-movable solid: the "
          "table, the cabinet's parts, the books; not the floor or the robot's own body");
  j.BeginObject("orders");
  for (const auto& [order, c] : s.per_order) {
    j.BeginObject(order.c_str());
    j.Value("runs", c.first);
    j.Value("successes", c.second);
    j.EndObject();
  }
  j.EndObject();
  j.BeginObject("faults");
  for (const auto& [kind, c] : s.faults) {
    j.BeginObject(kind.c_str());
    j.Value("injected", c.injected);
    j.Value("fired", c.fired);
    j.Value("recovered", c.recovered);
    j.EndObject();
  }
  j.EndObject();
  WriteTrialsSettings(j, config);
  WriteProfileJson(j, "profile", config.profile);
  j.BeginArray("failures");
  for (const auto& [run, reason] : s.failures) {
    j.BeginObject();
    j.Value("run", run);
    j.Value("reason", reason);
    j.EndObject();
  }
  j.EndArray();
  j.Value("wall_time_s", s.wall_s);
  j.Value("mean_wall_time_s", s.wall_s / runs);
  j.BeginArray("records");
  for (const auto& r : results) WriteTrialRecord(j, r, config);
  j.EndArray();
  j.EndObject();
  return j.str();
}

}  // namespace pickplace::executive
