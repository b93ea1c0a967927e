# Office lobby, 12 × 23 m (the paper's real-world scene): reception, pillars, a lounge, a café
# and a bar; 11 chairs of six designs (office, armchair, tub, dining, cantilever, bar stool) as
# targets. Spot, 5 m effective range.
name: lobby
generator: lobby
seed: 3
size_x_m: 12
size_y_m: 23
height_m: 4.0
ceiling_m: 4.0
target_count: 11
start: {x_m: 6.0, y_m: 1.5, yaw_deg: 90}
robot: spot
effective_range_m: 5.0
