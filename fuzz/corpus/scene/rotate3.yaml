# The 3-object variant of the swap task (issue 5): three objects in the cabinet's bottom
# compartment rotate among three places. The soup can (thing0) stands at the back (loc_back),
# the blue box (thing1) in front of it (loc_front), blocking the way in, and the yellow box
# (thing2) at the front on the left (loc_left). The goal rotates them:
#   KIn(thing0, loc_front) ∧ KIn(thing1, loc_left) ∧ KIn(thing2, loc_back)
# (the can to the front, the blue box to the left, the yellow box to the back). Perception
# numbers objects back to front, then right to left, so the scene's ids are the ones it gives.
# loc_left stands 14 cm left of loc_front, not further: the cabinet builder still takes an object
# within about 12 cm of the left wall's inner face for that wall.
#
# Table, cabinet, books and robot as in swap.yaml (see its comments).
name: rotate3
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
  - id: thing2
    name: yellow box
    shape: box
    size: [0.05, 0.06, 0.07]
    pose: {xyz: [0.74, -0.03, 0.785]}
    colour: [210, 180, 30]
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
  - name: loc_left
    kind: goal
    pose: {xyz: [0.74, -0.03, 0.795]}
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
