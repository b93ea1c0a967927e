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
mission:
  name: warehouse
  platform: sim
  max_mission_time_s: 2400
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
sim:
  scene: warehouse
  camera:
    model: {width_px: 960, height_px: 440}
