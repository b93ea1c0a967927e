# Factory benchmark scene (§V-B): Husky UGV at 0.5-2.2 m/s, 15 m exploration grid, 8 m effective
# LiDAR range, 0.1 m resolution, M = 8 sectors, 0.1 m safe distance (§V-A).
seed: 1
resolution_m: 0.1
effective_range_m: 8.0
safe_distance_m: 0.1
sectors:
  count: 8
  radius_m: 3.0
  min_radius_m: 0.5
mission:
  name: factory
  platform: sim
  # Exploration is done by about 1670 s; the last sweep below ends 800 s after it at most.
  max_mission_time_s: 3000
robot: husky
planning:
  regions:
    grid_size_m: 15
    lph_half_m: 10
  # Late in the mission the frontier left is mostly inside machines and behind fences, where no
  # view resolves it: a frontier bin that one visit left unresolved is dropped (default: two),
  # and a geometric viewpoint is worth a visit only for 200 new frontier cells (default 15).
  # The robot arms' north sides lie between the arm and its work table, a gap the Husky fits in
  # but cannot turn in: their viewpoints are looked for where it can turn first, and at least
  # 0.3 m (the SAESM's goal tolerance) inside their observation space, so that a robot stopping
  # short of one still stands in it.
  # Measured (seed 1, without the sweep): complete at 1666.8 s, VP 87/88, map 99.8 %, 0
  # recoveries. Without edge_margin_m: complete at 2026.3 s, VP 82/88. Without prefer_turn_room,
  # with 60 cells: complete at 2045.3 s, VP 75/88; with prefer_turn_room and 60 cells: VP 85/88
  # but not complete by the 2400 s limit; with prefer_turn_room and 120 cells: complete at
  # 2372.3 s, VP 85/88 (too close to the limit); with the defaults: not complete, VP 73/88.
  geometric:
    frontier_max_attempts: 1
  pdls:
    min_new_coverage_cells: 200
  semantic:
    prefer_turn_room: true
    edge_margin_m: 0.3
  # The last sweep on the (x, y, heading) lattice: arm 2's sector 1, which the Husky reaches only
  # by a 9 m lattice path into the gap between the arm and its table, backing much of it at a
  # creep. Seed 1: complete at 2508.3 s, VP 88/88, 1 recovery, against 87/88 in 1666.8 s without
  # it (docs/experiments.md, "The last sweep on the lattice").
  sweep:
    enabled: true
    budget_s: 800
sim:
  scene: factory
  camera:
    model: {width_px: 960, height_px: 440}
