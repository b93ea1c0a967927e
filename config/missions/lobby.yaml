# Workspace lobby (§V-C): 12 × 23 m with 11 chairs of several designs. Spot at 0.9 m/s and
# 0.6 rad/s, 10 m exploration grid, 5.0 m effective range, 0.1 m resolution, M = 8 sectors,
# 0.1 m safe distance (§V-A).
seed: 1
resolution_m: 0.1
effective_range_m: 5.0
safe_distance_m: 0.1
sectors:
  count: 8
  radius_m: 2.0
  min_radius_m: 0.4
  # A model's box stands up to a voxel beyond the chair on each side; off the box's corners only
  # a box a voxel smaller says a place is within the radius of the chair (chair 7's sector 2 was
  # counted from 1.88 m off its model and 2.05 m off the chair). With the longer sweep below,
  # seeds 1-4: 315 of 316 sectors (79, 79, 79, 78), against 311 (78, 79, 75, 79); on in the
  # lobby only: in the office it costs 4 sectors (docs/experiments.md).
  narrow_corners: true
mission:
  name: lobby
  platform: sim
  max_mission_time_s: 1200
robot:
  profile: spot
  linear_speed_max_mps: 0.9     # §V-C: 0.9 m/s and 0.6 rad/s in the lobby
  angular_speed_max_radps: 0.6
mapping:
  # Every sweep's returns reach the object models (the 2 Hz camera sees one sweep in five); the
  # scripted lobby test measures 96.8 % object completeness with it, ~91 % without. Off by
  # default: elsewhere it grows false-positive models (firmware/mission/pipeline.h).
  fusion_window_ms: 400
planning:
  regions:
    grid_size_m: 10
    lph_half_m: 6
  # Between the lobby's chairs, tables and counters a registration cell's centre is often where
  # the roadmap does not reach, though a sector viewpoint of that cell is: the robot is sent to
  # that viewpoint instead of abandoning the cell. Seeds 1–4: 304 of 316 sectors (74, 78, 75,
  # 77) in 662.1 s mean, against 296 (74, 73, 74, 75) in 594.1 s. On the construction site 143
  # of 160 against 142 in 13 % more time, and on the Husky missions (seed 1) the office 81 of 94
  # instead of 84 and the warehouse not complete by its limit: off there (docs/experiments.md).
  semantic:
    link_members: true
  # The last sweep on the (x, y, heading) lattice, as on the construction site. Seeds 1–4: 311
  # of 316 sectors (78, 79, 75, 79) in 796.1 s mean, against 304 (74, 78, 75, 77) in 662.1 s
  # (docs/experiments.md, "The last sweep on the lattice").
  sweep:
    enabled: true
    budget_s: 400
sim:
  scene: lobby
  camera:
    model: {width_px: 960, height_px: 440}
