# A 2-DOF robot head with the motion range of seed 004 (28 deg pitch, 68 deg yaw).
id: head_2dof
urdf: head_2dof.urdf
base_link: base
joints: [HeadYaw, HeadPitch]
velocity_scale: 1.0
acceleration_limit_radps2: 20.0
chains:
  head: {base: base, tip: head}
neutral: center
postures:
  center: {}
camera:
  link: camera
  width: 640
  height: 480
  horizontal_fov_deg: 70
