# Malformed on purpose: the soup can's radius is a word, not a number.
# Loading it must fail with a message naming the field; used by
# tests/worldmodel/scene_yaml_test.cc and the command-line tests. Format: docs/scene_format.md.
name: bad_wrong_type_radius
table:
  pose: {xyz: [1.02, -0.32, 0.735]}
  size: [0.80, 1.20, 0.03]
  colour: [150, 110, 70]
cabinet:
  pose: {xyz: [0.785, -0.12, 0.75]}
  outer_size: [0.33, 0.60, 0.50]
  wall_thickness: 0.03
  shelf_heights: [0.27]
objects:
  - id: thing0
    name: soup can
    shape: cylinder
    radius: thick
    height: 0.085
    pose: {xyz: [0.86, -0.17, 0.7925]}
    colour: [190, 35, 30]
  - id: thing1
    name: blue box
    shape: box
    size: [0.05, 0.07, 0.075]
    pose: {xyz: [0.74, -0.17, 0.7875]}
    colour: [30, 60, 190]
regions:
  - name: loc_back
    kind: goal
    pose: {xyz: [0.86, -0.17, 0.795]}
    size: [0.08, 0.09, 0.09]
robot:
  base: {xyz: [0, 0, 0]}
  torso: 0.02
  head: {pan: -0.2, tilt: 0.6}
  right_arm: [-0.023, 1.1072, -1.5566, -2.124, -1.4175, -1.8417, 0.21436]
