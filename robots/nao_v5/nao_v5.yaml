# NAO V5 (H25). Joint limits, velocities and link lengths come from the URDF (never retyped here);
# the URDF is Aldebaran/SoftBank's, BSD-3 (LICENSE.txt); its meshes are not shipped.
id: nao_v5
urdf: nao_v50.urdf
base_link: torso
# controlled joints, in command order (the 26 actuated joints; RHipYawPitch mimics LHipYawPitch on
# the real robot and is commanded to the same value)
joints: [HeadYaw, HeadPitch,
         LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw, LHand,
         RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw, RHand,
         LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch, LAnkleRoll,
         RHipYawPitch, RHipRoll, RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll]
velocity_scale: 1.0              # fraction of the URDF velocity limits the safety filter allows
acceleration_limit_radps2: 40.0  # the URDF has none; per-joint overrides below
acceleration_limits: {LHand: 20.0, RHand: 20.0}
chains:
  left_arm: {base: torso, tip: l_wrist}
  right_arm: {base: torso, tip: r_wrist}
  head: {base: torso, tip: Head}
  left_leg: {base: torso, tip: l_sole}
  right_leg: {base: torso, tip: r_sole}
neutral: stand
postures:
  # values in rad; joints not listed are 0 (clipped into the URDF limits when loaded)
  stand: {LShoulderPitch: 1.40, LShoulderRoll: 0.25, LElbowYaw: -1.39, LElbowRoll: -1.00, LHand: 0.25,
          RShoulderPitch: 1.40, RShoulderRoll: -0.25, RElbowYaw: 1.39, RElbowRoll: 1.00, RHand: 0.25,
          LHipPitch: -0.45, LKneePitch: 0.70, LAnklePitch: -0.35,
          RHipPitch: -0.45, RKneePitch: 0.70, RAnklePitch: -0.35}
  crouch: {LShoulderPitch: 1.50, LShoulderRoll: 0.12, LElbowYaw: -1.20, LElbowRoll: -0.45,
           RShoulderPitch: 1.50, RShoulderRoll: -0.12, RElbowYaw: 1.20, RElbowRoll: 0.45,
           LHipPitch: -0.87, LKneePitch: 2.10, LAnklePitch: -1.18,
           RHipPitch: -0.87, RKneePitch: 2.10, RAnklePitch: -1.18}
  sit: {HeadPitch: 0.1, LShoulderPitch: 0.90, LShoulderRoll: 0.10, LElbowYaw: -1.50, LElbowRoll: -0.40,
        RShoulderPitch: 0.90, RShoulderRoll: -0.10, RElbowYaw: 1.50, RElbowRoll: 0.40,
        LHipYawPitch: -0.60, RHipYawPitch: -0.60, LHipPitch: -1.50, LKneePitch: 1.20, LAnklePitch: 0.90,
        RHipPitch: -1.50, RKneePitch: 1.20, RAnklePitch: 0.90}
camera:
  link: CameraTop_optical_frame
  width: 640
  height: 480
  horizontal_fov_deg: 60.97
