# Mock construction site (§V-C): 12 × 8 m, three window frames, a work platform and a cone.
# Spot at 0.7 m/s and 0.4 rad/s; 5 m exploration grid, 3.5 m effective range, 0.1 m resolution,
# M = 8 sectors, 0.1 m safe distance (§V-A).
seed: 1
resolution_m: 0.1
effective_range_m: 3.5
safe_distance_m: 0.1
sectors:
  count: 8
  radius_m: 2.5
  min_radius_m: 0.4
mission:
  name: construction
  platform: sim
  max_mission_time_s: 600
robot:
  profile: spot
  linear_speed_max_mps: 0.7     # §V-C: 0.7 m/s and 0.4 rad/s on the construction site
  angular_speed_max_radps: 0.4
planning:
  regions:
    grid_size_m: 5
    lph_half_m: 6
  # The last sweep: the sectors left when exploration is done, tried on the (x, y, heading)
  # lattice (driven in and backed out, turned part of the way, stepped sideways). Seed 1: VP
  # 40/40 in 494.8 s against 37/40 in 356.3 s; seeds 1–4: 158 of 160 against 142
  # (docs/experiments.md, "The last sweep on the lattice").
  sweep:
    enabled: true
sim:
  scene: construction
  camera:
    model: {width_px: 960, height_px: 440}
