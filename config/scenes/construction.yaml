# Mock construction site, 12 × 8 m (the paper's real-world scene): three freestanding window
# frames, a rolling work platform and a traffic cone as targets, among lumber, drywall, a
# partial stud wall and sawhorses. Spot, 3.5 m effective range.
name: construction
generator: construction
seed: 5
size_x_m: 12
size_y_m: 8
height_m: 4.0
ceiling_m: 4.0
target_count: 5
start: {x_m: 1.9, y_m: 4.6, yaw_deg: 0}
robot: spot
effective_range_m: 3.5
