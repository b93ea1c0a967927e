# Office, 40 × 40 × 5 m (the paper's benchmark scene): two crossing corridors, an open-plan
# office, rooms (meeting, private offices, storage, kitchen, conference), 13 office chairs as
# targets. Husky, 8 m effective range.
name: office
generator: office
seed: 11
size_x_m: 40
size_y_m: 40
height_m: 5.0
ceiling_m: 3.0
target_count: 13
start: {x_m: 20.0, y_m: 20.0, yaw_deg: 0}
robot: husky
effective_range_m: 8.0
