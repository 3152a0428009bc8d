# 2-DOF robot head (seed 004): the head follows the headset, or the MVN head relative to the chest.
robot: head_2dof
body_pose:
  HeadYaw:   {source: rotation, parent: T8, child: Head, axis: z, deadband_rad: 0.005}
  HeadPitch: {source: rotation, parent: T8, child: Head, axis: y, deadband_rad: 0.005}
headset:
  HeadYaw:   {source: headset, axis: yaw}
  HeadPitch: {source: headset, axis: pitch}
walk: {from_body: false}
posture_buttons: {dpad_up: center}
