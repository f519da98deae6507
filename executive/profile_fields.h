#pragma once

// Every field of the parameter profile, by name, for the profile's readers and writers
// (profile.cc): one list, so that a parameter added to a params struct and not here is neither
// read, written nor reported. A visitor V has `v(key, value&)` for a value and
// `v.Group(key, body)` for a nested group. Values set per run (seeds, the placement order) are
// not listed: reports give them with the run.

#include "executive/profile.h"

namespace pickplace::executive {

template <class V>
void Visit(V& v, worldmodel::CollisionMapParams& p) {
  v("stereo_voxel_m", p.stereo_voxel_m);
  v("laser_resolution_m", p.laser_resolution_m);
  v("known_object_margin_m", p.known_object_margin_m);
  v("laser_known_margin_m", p.laser_known_margin_m);
  v("laser_max_range_m", p.laser_max_range_m);
  v("laser_free_min_rays", p.laser_free_min_rays);
  v("laser_free_ratio", p.laser_free_ratio);
  v("laser_free_margin_m", p.laser_free_margin_m);
  v("laser_free_max_range_m", p.laser_free_max_range_m);
}

template <class V>
void Visit(V& v, segmentation::NoiseModel& p) {
  v("sigma_at_1m_m", p.sigma_at_1m_m);
  v("max_jump_spacings", p.max_jump_spacings);
}

template <class V>
void Visit(V& v, segmentation::SamplingParams& p) {
  v("grid_stride", p.grid_stride);
  v("normal_radius", p.normal_radius);
  v("voxel_size_m", p.voxel_size_m);
  v("normal_radius_m", p.normal_radius_m);
  v.Group("noise", [&] { Visit(v, p.noise); });
}

template <class V>
void Visit(V& v, segmentation::TableFinderParams& p) {
  v("max_tilt_rad", p.max_tilt_rad);
  v("max_normal_angle_rad", p.max_normal_angle_rad);
  v("inlier_distance_m", p.inlier_distance_m);
  v("inlier_sigmas", p.inlier_sigmas);
  v("label_distance_factor", p.label_distance_factor);
  v("label_hull_margin_m", p.label_hull_margin_m);
  v("ransac_iterations", p.ransac_iterations);
  v("ransac_subsample", p.ransac_subsample);
  v("refinement_iterations", p.refinement_iterations);
  v("min_samples", p.min_samples);
  v("min_sample_fraction", p.min_sample_fraction);
  v("min_area_m2", p.min_area_m2);
  v("min_piece_fraction", p.min_piece_fraction);
}

template <class V>
void Visit(V& v, segmentation::ShapeParams& p) {
  v("top_quantile", p.top_quantile);
  v("side_max_tilt_rad", p.side_max_tilt_rad);
  v("min_side_points", p.min_side_points);
  v("max_circle_rms_m", p.max_circle_rms_m);
  v("max_circle_rms_fraction", p.max_circle_rms_fraction);
  v("circle_to_box_rms", p.circle_to_box_rms);
  v("max_radius_m", p.max_radius_m);
  v("max_diameter_to_footprint", p.max_diameter_to_footprint);
}

template <class V>
void Visit(V& v, segmentation::CabinetSpecParams& p) {
  v("left_wall_inset_m", p.left_wall_inset_m);
  v("height_m", p.height_m);
  v("depth_m", p.depth_m);
  v("wall_thickness_m", p.wall_thickness_m);
  v("shelf_heights_m", p.shelf_heights_m);
  v("has_back", p.has_back);
  v("rightmost_quantile", p.rightmost_quantile);
  v("wall_evidence_height_m", p.wall_evidence_height_m);
  v("fit_window_m", p.fit_window_m);
  v("wall_search_m", p.wall_search_m);
  v("min_fit_points", p.min_fit_points);
}

template <class V>
void Visit(V& v, segmentation::ObjectSegmenterParams& p) {
  v.Group("prism", [&] {
    v("max_height_m", p.prism.max_height_m);
    v("hull_margin_m", p.prism.hull_margin_m);
    v("band_min_tilt_rad", p.prism.band_min_tilt_rad);
  });
  v.Group("pieces", [&] {
    v("cell_size", p.pieces.cell_size);
    v("cell_size_m", p.pieces.cell_size_m);
    v("max_normal_angle_rad", p.pieces.max_normal_angle_rad);
  });
  v.Group("convexity", [&] {
    v("concavity_tolerance_rad", p.convexity.concavity_tolerance_rad);
    v("min_concave_radius_m", p.convexity.min_concave_radius_m);
    v("min_segment_points", p.convexity.min_segment_points);
  });
  v.Group("occlusion", [&] {
    v("enabled", p.occlusion.enabled);
    v("min_colour_similarity", p.occlusion.min_colour_similarity);
    v("max_union_rms_ratio", p.occlusion.max_union_rms_ratio);
    v("union_rms_slack_m", p.occlusion.union_rms_slack_m);
    v("max_union_normal_angle_rad", p.occlusion.max_union_normal_angle_rad);
    v("occluder_margin_m", p.occlusion.occluder_margin_m);
    v("max_gap_fraction", p.occlusion.max_gap_fraction);
  });
  v.Group("containers", [&] {
    v("enabled", p.containers.enabled);
    v("max_radius_m", p.containers.max_radius_m);
    v("max_offset", p.containers.max_offset);
  });
  v.Group("appendages", [&] {
    v("max_points", p.appendages.max_points);
    v("max_fraction", p.appendages.max_fraction);
    v("max_gap_m", p.appendages.max_gap_m);
  });
  v.Group("filter", [&] {
    v("min_points", p.filter.min_points);
    v("min_height_m", p.filter.min_height_m);
  });
}

template <class V>
void Visit(V& v, segmentation::SceneSegmenterParams& p) {
  v.Group("sampling", [&] { Visit(v, p.segmentation.sampling); });
  v.Group("table", [&] { Visit(v, p.segmentation.table); });
  v.Group("objects", [&] { Visit(v, p.segmentation.objects); });
  v.Group("shapes", [&] { Visit(v, p.segmentation.shapes); });
  v("max_organized_points", p.segmentation.max_organized_points);
  v("min_table_height_m", p.min_table_height_m);
  v("max_table_height_m", p.max_table_height_m);
  v("max_planes", p.max_planes);
  v("min_table_share", p.min_table_share);
  v("level_plane_join_m", p.level_plane_join_m);
  v("table_band_m", p.table_band_m);
  v("table_thickness_m", p.table_thickness_m);
  v.Group("cabinet", [&] { Visit(v, p.cabinet); });
  v("min_object_top_m", p.min_object_top_m);
  v("max_object_top_m", p.max_object_top_m);
  v("cabinet_margin_m", p.cabinet_margin_m);
  v("appendage_max_points", p.appendage_max_points);
  v("object_overhang_m", p.object_overhang_m);
  v("id_match_distance_m", p.id_match_distance_m);
}

template <class V>
void Visit(V& v, pipeline::PerceptionParams& p) {
  v("crop_min", p.crop_min);
  v("crop_max", p.crop_max);
  v("max_stereo_points", p.max_stereo_points);
  v("max_laser_points", p.max_laser_points);
  v.Group("segmenter", [&] { Visit(v, p.segmenter); });
  v.Group("collision_map", [&] { Visit(v, p.collision_map); });
  v("keep_unseen_furniture", p.keep_unseen_furniture);
}

template <class V>
void Visit(V& v, pipeline::ObjectTrackerParams& p) {
  v("placed_match_distance_m", p.placed_match_distance_m);
  v("kind_mismatch_m", p.kind_mismatch_m);
  v("slipped_match_distance_m", p.slipped_match_distance_m);
  v("remember_unseen", p.remember_unseen);
  v("view_margin_px", p.view_margin_px);
  v("hole_window_px", p.hole_window_px);
}

template <class V>
void Visit(V& v, PrimitiveRunnerParams& p) {
  v.Group("tracker", [&] { Visit(v, p.tracker); });
  v("sweep_moved_m", p.sweep_moved_m);
  v("drop_moved_from_kept_sweep", p.drop_moved_from_kept_sweep);
  v("set_down_margin_m", p.set_down_margin_m);
}

template <class V>
void Visit(V& v, planning::motion::MoveParams& p) {
  v("planner", p.planner);
  v("range_rad", p.range_rad);
  v("check_resolution_m", p.check_resolution_m);
  v("simplify", p.simplify);
  v("simplify_time_s", p.simplify_time_s);
  v("max_attempts", p.max_attempts);
  v("max_time_s", p.max_time_s);
}

template <class V>
void Visit(V& v, planning::motion::StraightLineParams& p) {
  v("desired_length_m", p.desired_length_m);
  v("min_length_m", p.min_length_m);
  v("step_m", p.step_m);
  v("max_joint_jump_rad", p.max_joint_jump_rad);
  v("check_resolution_m", p.check_resolution_m);
}

template <class V>
void Visit(V& v, planning::motion::GraspParams& p) {
  v("forward_pitches_rad", p.forward_pitches_rad);
  v("height_offsets_m", p.height_offsets_m);
  v("yaw_offsets_rad", p.yaw_offsets_rad);
  v("round_objects_face_shoulder", p.round_objects_face_shoulder);
  v("box_turned_face_min_rad", p.box_turned_face_min_rad);
  v("top_grasps", p.top_grasps);
  v("top_clearance_m", p.top_clearance_m);
  v("max_width_m", p.max_width_m);
}

template <class V>
void Visit(V& v, planning::motion::IkParams& p) {
  v("free_joint_samples", p.free_joint_samples);
  v("position_tolerance_m", p.position_tolerance_m);
  v("orientation_tolerance_rad", p.orientation_tolerance_rad);
  v("limit_margin_rad", p.limit_margin_rad);
  v("refine_factor", p.refine_factor);
}

template <class V>
void Visit(V& v, planning::motion::CollisionCheckerParams& p) {
  v("padding_m", p.robot.padding_m);
  v("gripper_opening_m", p.robot.gripper_opening_m);
  v("torso_min_m", p.torso_min_m);
  v("torso_max_m", p.torso_max_m);
  v("grid_margin_m", p.grid_margin_m);
}

template <class V>
void Visit(V& v, planning::motion::PickPlaceParams& p) {
  v.Group("move", [&] { Visit(v, p.move); });
  v.Group("approach", [&] { Visit(v, p.approach); });
  v.Group("depart", [&] { Visit(v, p.depart); });
  v("lift_direction", p.lift_direction);
  v.Group("grasps", [&] { Visit(v, p.grasps); });
  v.Group("ik", [&] { Visit(v, p.ik); });
  v.Group("checker", [&] { Visit(v, p.checker); });
  v("max_grasps", p.max_grasps);
  v("max_ik_solutions", p.max_ik_solutions);
  v("extra_ik_solutions", p.extra_ik_solutions);
  v("max_placements", p.max_placements);
  v("noise_band_m", p.noise_band_m);
  v("closed_fingers_margin_m", p.closed_fingers_margin_m);
  v("held_move_padding_m", p.held_move_padding_m);
  v("max_release_height_m", p.max_release_height_m);
  v("release_step_m", p.release_step_m);
  v("placement_step_m", p.placement_step_m);
  v("placement_turns_rad", p.placement_turns_rad);
  v("reach_turn_min_rad", p.reach_turn_min_rad);
}

template <class V>
void Visit(V& v, planning::pickplace::OperatorCosts& p) {
  v("scan", p.scan);
  v("look_at", p.look_at);
  v("confirm_position", p.confirm_position);
  v("place_k", p.place_k);
  v("place", p.place);
  v("pick", p.pick);
  v("clear", p.clear);
  v("remove", p.remove);
  v("ungrasp", p.ungrasp);
}

template <class V>
void Visit(V& v, planning::pickplace::ParkingParams& p) {
  v.Group("spots", [&] {
    v("grid_step_m", p.spots.grid_step_m);
    v("named_parking_first", p.spots.named_parking_first);
    v("spread_cap_m", p.spots.spread_cap_m);
    v("spread_step_m", p.spots.spread_step_m);
    v("max_examined", p.spots.max_examined);
    v("max_candidates", p.spots.max_candidates);
  });
  v.Group("space", [&] {
    v("margin_m", p.space.margin_m);
    v("clearance_m", p.space.clearance_m);
  });
  v.Group("room", [&] {
    v("object_clearance_m", p.room.object_clearance_m);
    v("headroom_m", p.room.headroom_m);
    v("round_headroom_m", p.room.round_headroom_m);
  });
  v.Group("sight", [&] {
    v("require_line_of_sight", p.sight.require_line_of_sight);
    v("min_sight_fraction", p.sight.min_sight_fraction);
    v("sight_step_m", p.sight.sight_step_m);
    v("sight_near_m", p.sight.sight_near_m);
  });
  v.Group("turns", [&] {
    v("face_shoulder", p.turns.face_shoulder);
    v("turn_round_objects_only", p.turns.turn_round_objects_only);
    v("min_turn_rad", p.turns.min_turn_rad);
  });
  v.Group("fetch", [&] {
    v("max_reach_m", p.fetch.max_reach_m);
    v("reach_grasps", p.fetch.reach_grasps);
    v("reach_ik_solutions", p.fetch.reach_ik_solutions);
    v("check_grasp_lines", p.fetch.check_grasp_lines);
    v("grasp_line_solutions", p.fetch.grasp_line_solutions);
    v("fetch_margin_m", p.fetch.fetch_margin_m);
  });
}

template <class V>
void Visit(V& v, planning::pickplace::DomainParams& p) {
  v("strict_in", p.strict_in);
  v("order_penalty", p.order_penalty);
  v.Group("costs", [&] { Visit(v, p.costs); });
  v("cost_per_rad", p.cost_per_rad);
  v("max_grasps", p.max_grasps);
  v("parking_avoids_goal_regions", p.parking_avoids_goal_regions);
  v.Group("parking", [&] { Visit(v, p.parking); });
  v("regrasp_for_place", p.regrasp_for_place);
  v("pick_checks_holding_for", p.pick_checks_holding_for);
  v("pick_via_parking", p.pick_via_parking);
  v("motion_time_limit_s", p.motion_time_limit_s);
}

template <class V>
void Visit(V& v, planning::hpn::HpnParams& p) {
  v("max_expansions", p.search.max_expansions);
  v("max_nodes", p.search.max_nodes);
  v("search_time_limit_s", p.search.time_limit_s);
  v("heuristic_weight", p.search.heuristic_weight);
  v("max_replans", p.max_replans);
  v("max_total_replans", p.max_total_replans);
  v("max_depth", p.max_depth);
  v("max_retries_without_progress", p.max_retries_without_progress);
}

/// The whole profile.
template <class V>
void VisitProfile(V& v, Profile& p) {
  v.Group("perception", [&] { Visit(v, p.runner.perception); });
  v.Group("runner", [&] { Visit(v, p.runner); });
  v.Group("motion", [&] { Visit(v, p.domain.motion); });
  v.Group("domain", [&] { Visit(v, p.domain); });
  v.Group("hpn", [&] { Visit(v, p.hpn); });
}

}  // namespace pickplace::executive
