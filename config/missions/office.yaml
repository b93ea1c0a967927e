# Office benchmark scene (§V-B): Husky UGV at 0.5-2.2 m/s, 15 m exploration grid, 8 m effective
# LiDAR range, 0.1 m resolution, M = 8 sectors, 0.1 m safe distance (§V-A).
seed: 1
resolution_m: 0.1
effective_range_m: 8.0
safe_distance_m: 0.1
sectors:
  count: 8
  radius_m: 2.5
  min_radius_m: 0.5
mission:
  name: office
  platform: sim
  # Exploration is done by about 1540 s; the last sweep below ends 1200 s after it at most (the
  # turns exploration takes in between not counted): about 3035 s with seed 1, when it has
  # tried every sector left.
  max_mission_time_s: 3600
robot: husky
planning:
  regions:
    grid_size_m: 15
    lph_half_m: 10
  # The last sweep on the (x, y, heading) lattice, as on Spot, with the time the office's
  # distances ask (150 s by default). Seed 1: VP 88/94 in 2362.3 s against 84/94 in 1539.3 s
  # (docs/experiments.md, "The last sweep on the lattice").
  sweep:
    enabled: true
    # 800 s ran out before every sector left was tried: seed 1 ended chair 2's sector 3 for it,
    # seed 2 chair 1's sector 0. With 1200 s each seed tries all of them, the last by 3010 s.
    # Seed 2: VP 92/94 in 2988.3 s against 91/94 in 2972.3 s; seed 1: 93/94 in 3034.3 s, as in
    # 2914.3 s before.
    budget_s: 1200
    # Lattice moves with less than 0.1 m to spare about the body cost twice their time, so a
    # path keeps off the desks where there is room: a cell the map adds beside a path that hugs
    # them had the safety task refuse it (chair 12's sector 0, three times). Seed 1: VP 89/94 in
    # 2351.3 s against 88/94 in 2362.3 s; 0.2 m: 87/94.
    clearance_cost: 1.0
    # Where no goal with the model in clear view (at most 25 % of it hidden) is reached, or none
    # is there, solve once more with goals that hide up to 95 % of it: three of the office's
    # chairs are seen only under desks or through a gap in the panels (chair 3's sector 0,
    # chair 13's sector 2). Seed 1: VP 92/94 in 2945.8 s against 90/94 in 2294.8 s.
    fallback_occluded_fraction: 0.95
    # Where the lattice from the robot reaches no goal place from the roadmap, once more on one
    # half a cell over: its points may all miss a strip where the body only just fits (chair
    # 13's sector 2, in the gap in the panels). Seed 1: VP 93/94 in 2914.3 s against 92/94 in
    # 2942.8 s; seed 2: the same run (91/94).
    entry_shift: true
sim:
  scene: office
  camera:
    model: {width_px: 960, height_px: 440}
mapping:
  occupancy:
    # One ray per end cell and sweep: a 128-beam sweep ends tens of returns in a close surface
    # cell, and walking them all was most of the mapping task. Here it merges 81 % of the rays
    # (mapping p50 27 -> 19 ms per sweep) and the mission runs at 3.3x real time instead of
    # 2.3x; it completes with 13 of 13 chairs, no false positive, no recovery. It loses free
    # slivers next to surfaces that only the dropped rays cross, which matters where the robot
    # only just fits (construction: VP 33/40 with it, 36/40 without), so it is off by default.
    discretize: true
