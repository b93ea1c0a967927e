# Boston Dynamics Spot with an Ouster OS-1-128 on a mast and a Spot CAM panoramic payload.
# Speeds: the paper's real-world runs (§V-C): 0.7 m/s and 0.4 rad/s on the construction site,
# 0.9 m/s and 0.6 rad/s in the lobby.
name: spot
length_m: 1.10            # body incl. legs' footprint at a stand
width_m: 0.50
height_m: 0.95            # top of the LiDAR
ground_clearance_m: 0.10  # Spot steps over what is lower (a frame's foot, a cable); the 0.1 m
                          # map's floor layer could not show it anyway
linear_speed_min_mps: 0.7
linear_speed_max_mps: 0.9
angular_speed_min_radps: 0.4
angular_speed_max_radps: 0.6
linear_accel_mps2: 1.0
linear_decel_mps2: 2.5      # braking (emergency stops)
angular_accel_radps2: 1.5
can_turn_in_place: true
lateral_speed_max_mps: 0.5  # Spot steps sideways (its walking gait; well under its limit)
lateral_accel_mps2: 0.5
lidar:                     # Ouster sensor frame on the body (Ouster's +x forward here)
  x_m: -0.05
  y_m: 0.0
  z_m: 0.85
  roll_deg: 0
  pitch_deg: 0
  yaw_deg: 0
camera:                    # Spot CAM panorama centre, x forward
  x_m: 0.05
  y_m: 0.0
  z_m: 0.72
  roll_deg: 0
  pitch_deg: 0
  yaw_deg: 0
