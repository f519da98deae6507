# pickplace scene; format: docs/scene_format.md
name: swap
table:
  pose: {xyz: [1.02, -0.32, 0.735]}
  size: [0.8, 1.2, 0.03]
  leg_width: 0.05
  colour: [150, 110, 70]
cabinet:
  pose: {xyz: [0.785, -0.12, 0.75]}
  outer_size: [0.33, 0.6, 0.5]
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
    pose: {xyz: [0.73, 0.23, 0.855]}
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
    size: [0.1, 0.1, 0.09]
  - name: park_b
    kind: parking
    pose: {xyz: [0.72, -0.66, 0.795]}
    size: [0.1, 0.1, 0.09]
robot:
  base: {xyz: [0, 0, 0]}
  torso: 0.02
  head: {pan: -0.2, tilt: 0.6}
  right_arm: [-1.57, 0, -1.57, -1.7, 0, -0.6, 0]
  left_arm: [0.06, 1.25, 1.79, -1.68, -1.73, -0.1, -0.09]
  right_gripper: 0
