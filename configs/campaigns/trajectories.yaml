# The paper's disturbances over four reference shapes: the square, a circle, a figure-eight
# and random waypoints, with ±20 % mass and ±30 % inertia.
scenario: ../scenarios/paper.yaml
seed: 5000
draws:
  trajectory.kind: {choice: [paper_square, circle, figure_eight, random_waypoints]}
  plant.mass_scale: {uniform: [0.8, 1.2]}
  plant.inertia_scale: {uniform: [0.7, 1.3]}
  initial_offset_ned: {uniform: [-0.2, 0.2]}
random_waypoints: {count: 5, box_m: [3.0, 3.0, 0.5], segment_s: 8.0, hover_s: 5.0}
