# A generic bimanual robot driven by Cartesian hand targets through IK (seed 003's use case).
id: bimanual
urdf: bimanual.urdf
base_link: torso
joints: [LeftShoulderYaw, LeftShoulderPitch, LeftShoulderRoll, LeftElbow, LeftWristPitch, LeftWristRoll,
         RightShoulderYaw, RightShoulderPitch, RightShoulderRoll, RightElbow, RightWristPitch, RightWristRoll]
velocity_scale: 1.0
acceleration_limit_radps2: 10.0
chains:
  left_arm: {base: torso, tip: l_tool}
  right_arm: {base: torso, tip: r_tool}
neutral: ready
postures:
  ready: {LeftShoulderPitch: 0.3, LeftElbow: -1.2, LeftWristPitch: -0.4,
          RightShoulderPitch: 0.3, RightElbow: -1.2, RightWristPitch: -0.4}
camera:
  link: camera
  width: 640
  height: 480
  horizontal_fov_deg: 70
