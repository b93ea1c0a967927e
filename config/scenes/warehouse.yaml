# Warehouse, 40 × 60 × 5 m: six double pallet-rack rows with 3.2 m aisles, a cross aisle, a
# loading area with docks, a staging area with an office; 9 forklifts as targets. Husky, 8 m.
name: warehouse
generator: warehouse
seed: 23
size_x_m: 40
size_y_m: 60
height_m: 5.0
ceiling_m: 5.0
target_count: 9
start: {x_m: 20.0, y_m: 2.5, yaw_deg: 90}
robot: husky
effective_range_m: 8.0
