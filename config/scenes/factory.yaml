# Factory, 45 × 70 × 5 m: fenced robot cells, CNC machines, conveyors and a press line with
# narrow passages, a storage zone with racks; 7 robot arms and 4 forklifts as targets (11).
# Husky, 8 m.
name: factory
generator: factory
seed: 37
size_x_m: 45
size_y_m: 70
height_m: 5.0
ceiling_m: 5.0
target_count: 11
start: {x_m: 22.5, y_m: 2.0, yaw_deg: 90}
robot: husky
effective_range_m: 8.0
