# Warehouse benchmark scene (§V-B): Husky UGV at 0.5-2.2 m/s, 15 m exploration grid, 8 m effective
# LiDAR range, 0.1 m resolution, M = 8 sectors, 0.1 m safe distance (§V-A).
seed: 1
resolution_m: 0.1
effective_range_m: 8.0
safe_distance_m: 0.1
sectors:
  count: 8
  radius_m: 3.0
  min_radius_m: 0.5
  # Forklift 2's sectors 3 and 4 are seen only from a strip 0.53 m from it, in a 1.2 m aisle:
  # narrowed by a voxel at the inner radius, the planner's space put the body into the rack.
  # Off, with safety.back_along_path below, seed 1 observes all 62 sectors (60/62 with both at
  # their defaults; off alone, the Husky wedged beside forklift 4 at 528 s).
  narrow_min_radius: false
mission:
  name: warehouse
  platform: sim
  # Exploration is done by about 2080 s; the last sweep below ends 800 s after it at most, and
  # what it turns up of the frontier takes another 160 s.
  max_mission_time_s: 3600
robot: husky
planning:
  regions:
    grid_size_m: 15
    lph_half_m: 10
  # Between the racks' shelves and boxes most of the frontier left is never resolved from the
  # aisles: a geometric viewpoint is worth a visit only for 60 new frontier cells (default 15).
  # Measured on earlier builds: complete at 1744 s, VP 56/62, against not complete by 2400 s, VP
  # 54/62. With the build of 2026-12-24: complete at 2079.8 s, VP 56/62.
  pdls:
    min_new_coverage_cells: 60
  # The last sweep on the (x, y, heading) lattice, with the time the warehouse's distances ask.
  # Seed 1: complete at 3036.8 s, VP 60/62, 5 recoveries, against 56/62 in 2079.8 s without it
  # (docs/experiments.md, "The last sweep on the lattice").
  sweep:
    enabled: true
    budget_s: 800
safety:
  # No room to turn on the spot towards a path that leads off behind: drive it backwards.
  back_along_path: true
sim:
  scene: warehouse
  camera:
    model: {width_px: 960, height_px: 440}
