# Mock construction site (§V-C): 12 × 8 m, three window frames, a work platform and a cone.
# Spot, 5 m grid, 3.5 m effective range, 0.1 m resolution, M = 8 sectors, 0.1 m safe distance.
seed: 1
mission:
  name: construction
  platform: sim
  max_mission_time_s: 600
robot: spot
