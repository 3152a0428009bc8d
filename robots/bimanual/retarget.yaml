# Bimanual arms driven by Cartesian hand targets (seed 003 method 3): hand displacement since
# tracking started, orientation from the palm frame, solved by KDL on the URDF chains.
robot: bimanual
hands:
  enabled: true
  left_chain: left_arm
  right_chain: right_arm
  position_scale: 1.0
  orientation: true
  max_position_error_m: 0.01
walk: {from_body: false}
posture_buttons: {dpad_up: ready}
