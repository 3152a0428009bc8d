# Robot-led example movements for `mimic calibrate` (seed 000 section 4.2, Figure 4 (a)-(k)):
# the robot announces each motion, counts down, and moves start -> end -> start `repetitions`
# times at the given speed while operator/robot samples are logged. Joints not named hold the
# neutral posture. Values in rad.
robot: nao_v5
repetitions: 6           # seed 000: 5-10 repetitions of each motion
hold_s: 0.4              # pause at the start and end pose of each repetition
# the networks trained (one per joint) and the relative rotations that feed them (seed 000 Table 1)
learn:
  HeadYaw: [Neck.*]
  HeadPitch: [Neck.*]
  LShoulderPitch: [LeftShoulder.*]
  LShoulderRoll: [LeftShoulder.*]
  LElbowYaw: [LeftElbow.*]
  LElbowRoll: [LeftElbow.*]
  RShoulderPitch: [RightShoulder.*]
  RShoulderRoll: [RightShoulder.*]
  RElbowYaw: [RightElbow.*]
  RElbowRoll: [RightElbow.*]
  LHipRoll: [LeftHip.*]
  LHipPitch: [LeftHip.*]
  LKneePitch: [LeftKnee.*]
  RHipRoll: [RightHip.*]
  RHipPitch: [RightHip.*]
  RKneePitch: [RightKnee.*]
motions:
  - name: arms_forward          # (a) shoulder pitch
    say: "Raise both arms forward, then lower them."
    duration_s: 2.0
    start: {LShoulderPitch: 1.5, RShoulderPitch: 1.5, LShoulderRoll: 0.1, RShoulderRoll: -0.1, LElbowRoll: -0.1, RElbowRoll: 0.1}
    end:   {LShoulderPitch: 0.0, RShoulderPitch: 0.0, LShoulderRoll: 0.1, RShoulderRoll: -0.1, LElbowRoll: -0.1, RElbowRoll: 0.1}
  - name: arms_up               # (b) shoulder pitch
    say: "Raise both arms above your head."
    duration_s: 2.5
    start: {LShoulderPitch: 1.5, RShoulderPitch: 1.5, LShoulderRoll: 0.1, RShoulderRoll: -0.1, LElbowRoll: -0.1, RElbowRoll: 0.1}
    end:   {LShoulderPitch: -1.2, RShoulderPitch: -1.2, LShoulderRoll: 0.1, RShoulderRoll: -0.1, LElbowRoll: -0.1, RElbowRoll: 0.1}
  - name: left_arm_swing        # (c) shoulder pitch, one arm
    say: "Swing your left arm forward and back."
    duration_s: 1.5
    start: {LShoulderPitch: 1.9, LShoulderRoll: 0.1, LElbowRoll: -0.1, RShoulderPitch: 1.5}
    end:   {LShoulderPitch: 0.5, LShoulderRoll: 0.1, LElbowRoll: -0.1, RShoulderPitch: 1.5}
  - name: arms_sideways         # (d) shoulder roll
    say: "Lift both arms out to the side."
    duration_s: 2.0
    start: {LShoulderPitch: 1.5, RShoulderPitch: 1.5, LShoulderRoll: 0.0, RShoulderRoll: 0.0, LElbowRoll: -0.1, RElbowRoll: 0.1}
    end:   {LShoulderPitch: 1.5, RShoulderPitch: 1.5, LShoulderRoll: 1.25, RShoulderRoll: -1.25, LElbowRoll: -0.1, RElbowRoll: 0.1}
  - name: arms_open_forward     # (e) shoulder roll with the arms forward
    say: "Hold your arms forward and open them."
    duration_s: 2.0
    start: {LShoulderPitch: 0.2, RShoulderPitch: 0.2, LShoulderRoll: -0.25, RShoulderRoll: 0.25, LElbowRoll: -0.1, RElbowRoll: 0.1}
    end:   {LShoulderPitch: 0.2, RShoulderPitch: 0.2, LShoulderRoll: 1.2, RShoulderRoll: -1.2, LElbowRoll: -0.1, RElbowRoll: 0.1}
  - name: right_arm_sideways    # (f) shoulder roll, one arm
    say: "Lift your right arm out to the side."
    duration_s: 1.5
    start: {RShoulderPitch: 1.5, RShoulderRoll: -0.1, RElbowRoll: 0.1, LShoulderPitch: 1.5}
    end:   {RShoulderPitch: 1.5, RShoulderRoll: -1.3, RElbowRoll: 0.1, LShoulderPitch: 1.5}
  - name: elbows_bend           # (g) elbow roll
    say: "Bend both elbows."
    duration_s: 1.5
    start: {LShoulderPitch: 0.8, RShoulderPitch: 0.8, LShoulderRoll: 0.3, RShoulderRoll: -0.3, LElbowYaw: -1.2, RElbowYaw: 1.2, LElbowRoll: -0.1, RElbowRoll: 0.1}
    end:   {LShoulderPitch: 0.8, RShoulderPitch: 0.8, LShoulderRoll: 0.3, RShoulderRoll: -0.3, LElbowYaw: -1.2, RElbowYaw: 1.2, LElbowRoll: -1.5, RElbowRoll: 1.5}
  - name: elbows_twist          # (h) elbow roll and yaw
    say: "Bend your elbows and turn your forearms."
    duration_s: 2.0
    start: {LShoulderPitch: 1.0, RShoulderPitch: 1.0, LShoulderRoll: 0.2, RShoulderRoll: -0.2, LElbowYaw: -1.8, RElbowYaw: 1.8, LElbowRoll: -0.8, RElbowRoll: 0.8}
    end:   {LShoulderPitch: 1.0, RShoulderPitch: 1.0, LShoulderRoll: 0.2, RShoulderRoll: -0.2, LElbowYaw: 0.5, RElbowYaw: -0.5, LElbowRoll: -1.3, RElbowRoll: 1.3}
  - name: lean_sideways         # (i) hip roll (ankle roll follows)
    say: "Shift your weight to the left and back."
    duration_s: 2.0
    start: {LHipRoll: 0.0, RHipRoll: 0.0, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
    end:   {LHipRoll: 0.35, RHipRoll: 0.35, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
  - name: squat                 # (j) hip, knee and ankle pitch
    say: "Squat down slowly, then stand up."
    duration_s: 2.5
    start: {LHipPitch: -0.1, RHipPitch: -0.1, LKneePitch: 0.1, RKneePitch: 0.1, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
    end:   {LHipPitch: -0.9, RHipPitch: -0.9, LKneePitch: 1.8, RKneePitch: 1.8, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
  - name: lean_forward          # (k) hip pitch
    say: "Lean forward from the hips."
    duration_s: 2.0
    start: {LHipPitch: 0.0, RHipPitch: 0.0, LKneePitch: 0.0, RKneePitch: 0.0, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
    end:   {LHipPitch: -0.7, RHipPitch: -0.7, LKneePitch: 0.0, RKneePitch: 0.0, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
  - name: head_turn             # head yaw
    say: "Turn your head left and right."
    duration_s: 2.0
    start: {HeadYaw: -1.2, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
    end:   {HeadYaw: 1.2, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
  - name: head_nod              # head pitch
    say: "Look up, then down."
    duration_s: 1.5
    start: {HeadPitch: -0.6, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
    end:   {HeadPitch: 0.45, LShoulderPitch: 1.4, RShoulderPitch: 1.4}
