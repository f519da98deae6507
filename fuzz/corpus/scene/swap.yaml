# The swap task (docs/architecture.md, "The planner and the domain"): the soup can (thing0) stands at the back of the cabinet's
# bottom compartment, the blue box (thing1) in front of it, blocking the way in. The goal swaps
# them: the box to loc_back, the can to loc_front.
#
# World frame: the floor at z = 0, the PR2's base_footprint at the origin facing +x.
# The cabinet follows the original world specification: 50 cm high, 33 cm deep, a shelf at
# 27 cm, 3 cm walls, its left wall 10 cm right of the table's left edge and its front flush with
# the table's front edge (x = 0.62). Books stand on the strip of table left of the cabinet.
name: swap
table:
  pose: {xyz: [1.02, -0.32, 0.735]}   # top surface at 0.75 m; front edge x = 0.62, left edge y = 0.28
  size: [0.80, 1.20, 0.03]
  leg_width: 0.05
  colour: [150, 110, 70]
cabinet:
  pose: {xyz: [0.785, -0.12, 0.75]}   # footprint centre; open towards the robot (-x)
  outer_size: [0.33, 0.60, 0.50]
  wall_thickness: 0.03
  shelf_heights: [0.27]
  back: false
  colour: [205, 195, 175]
objects:
  - id: thing0
    name: soup can
    shape: cylinder
    radius: 0.033
    height: 0.085
    pose: {xyz: [0.86, -0.17, 0.7925]}
    colour: [190, 35, 30]
    movable: true
  - id: thing1
    name: blue box
    shape: box
    size: [0.05, 0.07, 0.075]
    pose: {xyz: [0.74, -0.17, 0.7875]}
    colour: [30, 60, 190]
    movable: true
  - id: book0
    name: green book
    shape: box
    size: [0.17, 0.03, 0.23]
    pose: {xyz: [0.72, 0.197, 0.865]}
    colour: [40, 120, 60]
    movable: false
  - id: book1
    name: red book
    shape: box
    size: [0.19, 0.03, 0.21]
    pose: {xyz: [0.73, 0.230, 0.855]}
    colour: [140, 30, 40]
    movable: false
  - id: book2
    name: grey book
    shape: box
    size: [0.16, 0.03, 0.24]
    pose: {xyz: [0.71, 0.263, 0.87]}
    colour: [90, 90, 100]
    movable: false
regions:
  - name: loc_back
    kind: goal
    pose: {xyz: [0.86, -0.17, 0.795]}
    size: [0.08, 0.09, 0.09]
  - name: loc_front
    kind: goal
    pose: {xyz: [0.74, -0.17, 0.795]}
    size: [0.08, 0.09, 0.09]
  - name: park_a
    kind: parking
    pose: {xyz: [0.72, -0.53, 0.795]}
    size: [0.10, 0.10, 0.09]
  - name: park_b
    kind: parking
    pose: {xyz: [0.72, -0.66, 0.795]}
    size: [0.10, 0.10, 0.09]
robot:
  base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
  torso: 0.02
  head: {pan: -0.2, tilt: 0.6}
  right_arm: [-1.57, 0.0, -1.57, -1.7, 0.0, -0.6, 0.0]  # out to the side, clear of the body
  left_arm: [0.06, 1.25, 1.79, -1.68, -1.73, -0.1, -0.09]
  right_gripper: 0.0
