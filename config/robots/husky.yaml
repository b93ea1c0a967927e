# Clearpath Husky UGV with one OS-1-128 and a 360° camera rig (the paper's benchmark robot,
# §V-B: 0.5-2.2 m/s). Angular speeds are not given in the paper: Husky's rated maximum is
# 2 rad/s; we plan with 0.5-1.2 rad/s.
name: husky
length_m: 0.99
width_m: 0.67
height_m: 0.85            # top of the sensor mast
ground_clearance_m: 0.03
linear_speed_min_mps: 0.5
linear_speed_max_mps: 2.2
angular_speed_min_radps: 0.5
angular_speed_max_radps: 1.2
linear_accel_mps2: 1.0
linear_decel_mps2: 2.5      # braking (emergency stops)
angular_accel_radps2: 2.0
can_turn_in_place: true
lidar:
  x_m: 0.0
  y_m: 0.0
  z_m: 0.75
  roll_deg: 0
  pitch_deg: 0
  yaw_deg: 0
camera:
  x_m: 0.10
  y_m: 0.0
  z_m: 0.62
  roll_deg: 0
  pitch_deg: 0
  yaw_deg: 0
