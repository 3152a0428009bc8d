# NAO V5 retargeting (docs/retargeting.md). Angles in rad; limits come from the URDF.
robot: nao_v5
min_confidence: 0.5            # skeleton joints below this confidence are absent (seed 002 asks for 1.0 from NiTE)
body_pose:                     # Xsens MVN segments (operator/body_pose)
  # head: relative rotation T8 ("Chest") -> Head (seed 000 Table 1 "Neck"; seed 001 eqs. 1-2):
  # yaw as is, pitch x1.5 (seed 001's calibration), clipped to the URDF range
  HeadYaw:   {source: rotation, parent: T8, child: Head, axis: z, deadband_rad: 0.005}
  HeadPitch: {source: rotation, parent: T8, child: Head, axis: y, scale: 1.5, deadband_rad: 0.005}
  # arms: geometric angles from the shoulder, elbow and hand positions (seed 002, Table 2)
  LShoulderPitch: {source: arm, side: left, angle: shoulder_pitch, deadband_rad: 0.01}
  LShoulderRoll:  {source: arm, side: left, angle: shoulder_roll, deadband_rad: 0.01}
  LElbowYaw:      {source: arm, side: left, angle: elbow_yaw, deadband_rad: 0.01}
  LElbowRoll:     {source: arm, side: left, angle: elbow_roll, deadband_rad: 0.01}
  RShoulderPitch: {source: arm, side: right, angle: shoulder_pitch, deadband_rad: 0.01}
  RShoulderRoll:  {source: arm, side: right, angle: shoulder_roll, deadband_rad: 0.01}
  RElbowYaw:      {source: arm, side: right, angle: elbow_yaw, deadband_rad: 0.01}
  RElbowRoll:     {source: arm, side: right, angle: elbow_roll, deadband_rad: 0.01}
  # legs: relative rotations Pelvis -> UpperLeg (hip) and UpperLeg -> LowerLeg (knee), Table 1
  LHipRoll:   {source: rotation, parent: Pelvis, child: LeftUpperLeg, axis: x, deadband_rad: 0.01}
  LHipPitch:  {source: rotation, parent: Pelvis, child: LeftUpperLeg, axis: y, deadband_rad: 0.01}
  LKneePitch: {source: rotation, parent: LeftUpperLeg, child: LeftLowerLeg, axis: y, deadband_rad: 0.01}
  RHipRoll:   {source: rotation, parent: Pelvis, child: RightUpperLeg, axis: x, deadband_rad: 0.01}
  RHipPitch:  {source: rotation, parent: Pelvis, child: RightUpperLeg, axis: y, deadband_rad: 0.01}
  RKneePitch: {source: rotation, parent: RightUpperLeg, child: RightLowerLeg, axis: y, deadband_rad: 0.01}
skeleton:                      # 3D joints (operator/skeleton: pose estimator BODY_25, MVN_23 replay)
  LShoulderPitch: {source: arm, side: left, angle: shoulder_pitch, deadband_rad: 0.02}
  LShoulderRoll:  {source: arm, side: left, angle: shoulder_roll, deadband_rad: 0.02}
  LElbowYaw:      {source: arm, side: left, angle: elbow_yaw, deadband_rad: 0.02}
  LElbowRoll:     {source: arm, side: left, angle: elbow_roll, deadband_rad: 0.02}
  RShoulderPitch: {source: arm, side: right, angle: shoulder_pitch, deadband_rad: 0.02}
  RShoulderRoll:  {source: arm, side: right, angle: shoulder_roll, deadband_rad: 0.02}
  RElbowYaw:      {source: arm, side: right, angle: elbow_yaw, deadband_rad: 0.02}
  RElbowRoll:     {source: arm, side: right, angle: elbow_roll, deadband_rad: 0.02}
headset:                       # operator/headset overrides the head while fresh (seed 002 Table 3)
  HeadYaw:   {source: headset, axis: yaw}
  HeadPitch: {source: headset, axis: pitch}
gamepad:                       # full-body mode: wrists from the sticks, hands from the triggers (seed 002)
  LWristYaw: {source: stick_rate, axis: left_x, rate_radps: 1.5, invert: true}
  RWristYaw: {source: stick_rate, axis: right_x, rate_radps: 1.5, invert: true}
  LHand:     {source: trigger, axis: left_trigger, invert: true}    # trigger pressed = hand closed (0)
  RHand:     {source: trigger, axis: right_trigger, invert: true}
derived:                       # feet parallel to the ground (seed 000): ankles from hips and knees
  LAnklePitch: {source: ankle_parallel, side: left, angle: pitch}
  LAnkleRoll:  {source: ankle_parallel, side: left, angle: roll}
  RAnklePitch: {source: ankle_parallel, side: right, angle: pitch}
  RAnkleRoll:  {source: ankle_parallel, side: right, angle: roll}
walk:                          # seed 001 eqs. 3-7 (full-body mode) and the sticks (gamepad mode)
  from_body: true
  window_s: 0.1
  velocity_scale: 40
  turn_scale: 20
  min_normalised: 0.1
  max_forward_mps: 0.1
  max_side_mps: 0.05
  max_turn_radps: 0.5
  area_radius_m: 1.0
  stick_deadzone: 0.15
posture_buttons: {dpad_up: stand, dpad_down: sit, dpad_left: crouch}
