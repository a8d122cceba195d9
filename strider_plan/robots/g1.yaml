# Unitree G1, 29 DoF (rev 1.0), as shipped by the `example-robot-data` package.
# Schema: strider_plan/robots/config.py (RobotConfig). Lengths in m, angles in rad.
name: g1

urdf: {package: example-robot-data, path: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf}

# URDF root link; it gets the free joint in MuJoCo / the free flyer in Pinocchio.
base: {link: pelvis, free_joint: floating_base}
torso: {link: torso_link}
# Pelvis IMU (the base angular velocity / projected gravity of the observation).
imu: {link: imu_in_pelvis}

groups:
  legs:
    - left_hip_pitch_joint
    - left_hip_roll_joint
    - left_hip_yaw_joint
    - left_knee_joint
    - left_ankle_pitch_joint
    - left_ankle_roll_joint
    - right_hip_pitch_joint
    - right_hip_roll_joint
    - right_hip_yaw_joint
    - right_knee_joint
    - right_ankle_pitch_joint
    - right_ankle_roll_joint
  waist: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
  arms:
    - left_shoulder_pitch_joint
    - left_shoulder_roll_joint
    - left_shoulder_yaw_joint
    - left_elbow_joint
    - left_wrist_roll_joint
    - left_wrist_pitch_joint
    - left_wrist_yaw_joint
    - right_shoulder_pitch_joint
    - right_shoulder_roll_joint
    - right_shoulder_yaw_joint
    - right_elbow_joint
    - right_wrist_roll_joint
    - right_wrist_pitch_joint
    - right_wrist_yaw_joint

# Foot frame = ankle-roll origin projected onto the sole plane: the URDF's four contact spheres
# sit at z = -0.03 with radius 0.005, so the sole plane is 0.035 below the ankle-roll origin.
feet:
  left: {link: left_ankle_roll_link, sole_offset: [0.0, 0.0, -0.035]}
  right: {link: right_ankle_roll_link, sole_offset: [0.0, 0.0, -0.035]}
  sole:
    # Sole rectangle in the foot frame: x in [-l_r, l_f], y in [-w, w] (sphere centres + radius).
    l_r: 0.055
    l_f: 0.125
    w: 0.035
    # The whole-body QP's contact points (foot frame, on the sole plane): the corners of the
    # collision box below, 5 mm inside it. The URDF's heel spheres sit at y = ±0.025 (its toe
    # spheres at ±0.03); as the QP's points they left a fifth of the heel's lateral CoP range
    # unused and the noisy expert runs fell more often (20 seeds each, bullet_dodge /
    # stepping_stones / stairs_box: 2 / 2 / 1 falls at ±0.025, 1 / 0 / 0 at ±0.03, 1 / 1 / 2
    # with the corners 2 mm inside; strider_plan/experts/README.md, Session 5).
    contact_points:
      - [-0.05, 0.03, 0.0]
      - [-0.05, -0.03, 0.0]
      - [0.12, 0.03, 0.0]
      - [0.12, -0.03, 0.0]
    # MuJoCo foot collision: one box spanning the sole rectangle (4 corner contacts on flat
    # ground, a full sole edge on steps) instead of the URDF's 0.005 m spheres.
    collision: {shape: box, thickness: 0.02, sphere_radius: 0.005}

# Tracked "wrist" frames: the hand mounting flange (URDF left/right_rubber_hand, fixed to
# wrist_yaw_link 0.0415 m past the wrist-yaw axis). It is where any hand or gripper attaches,
# so targets stay valid if the rubber hand is replaced; it exists as a frame in Pinocchio/placo
# and is placed as a site on wrist_yaw_link in MuJoCo (which fuses the fixed link).
hands:
  left: {link: left_rubber_hand}
  right: {link: right_rubber_hand}

# Nominal standing posture (Unitree's G1 default knee bend; ankle pitch set to
# -(hip_pitch + knee) = -0.357 so that the soles are exactly flat with a level pelvis).
q0:
  left_hip_pitch_joint: -0.312
  left_hip_roll_joint: 0.0
  left_hip_yaw_joint: 0.0
  left_knee_joint: 0.669
  left_ankle_pitch_joint: -0.357
  left_ankle_roll_joint: 0.0
  right_hip_pitch_joint: -0.312
  right_hip_roll_joint: 0.0
  right_hip_yaw_joint: 0.0
  right_knee_joint: 0.669
  right_ankle_pitch_joint: -0.357
  right_ankle_roll_joint: 0.0
  waist_yaw_joint: 0.0
  waist_roll_joint: 0.0
  waist_pitch_joint: 0.0
  left_shoulder_pitch_joint: 0.2
  left_shoulder_roll_joint: 0.2
  left_shoulder_yaw_joint: 0.0
  left_elbow_joint: 0.6
  left_wrist_roll_joint: 0.0
  left_wrist_pitch_joint: 0.0
  left_wrist_yaw_joint: 0.0
  right_shoulder_pitch_joint: 0.2
  right_shoulder_roll_joint: -0.2
  right_shoulder_yaw_joint: 0.0
  right_elbow_joint: 0.6
  right_wrist_roll_joint: 0.0
  right_wrist_pitch_joint: 0.0
  right_wrist_yaw_joint: 0.0

# Pelvis-origin height above the (flat) soles at q0 with a level pelvis; FK-checked in tests.
pelvis_height: 0.7567

# PD gains of the joints: the experts run at them and new training runs learn at them (a policy card
# may carry its own; experts README, Session 15). Keys: a group (legs, waist, arms), a joint name or a
# glob over joint names; later entries override earlier ones.
pd:
  legs: {kp: 100.0, kd: 4.0}
  "*_ankle_*": {kp: 150.0, kd: 3.0}
  waist: {kp: 150.0, kd: 4.0}
  arms: {kp: 60.0, kd: 1.5}

# Reflected rotor inertia (kg m^2) of Unitree's actuators (7520-14, 7520-22, 5020, 4010;
# ankles and waist roll/pitch are driven by two 5020s). Same key rules as pd.
armature:
  "*_hip_pitch_joint": 0.010177520
  "*_hip_yaw_joint": 0.010177520
  waist_yaw_joint: 0.010177520
  "*_hip_roll_joint": 0.025101925
  "*_knee_joint": 0.025101925
  "*_ankle_*": 0.00721945
  waist_roll_joint: 0.00721945
  waist_pitch_joint: 0.00721945
  arms: 0.003609725
  "*_wrist_pitch_joint": 0.00425
  "*_wrist_yaw_joint": 0.00425

# q_target = q0 + action_scale * a
action_scale: 0.25

filter: {eps: 0.02, z_max: 0.25, kappa: 1.2, c2: planar, samples: 3}

step_model:
  max_forward: 0.40
  max_backward: 0.15
  lateral_min: 0.16
  lateral_max: 0.40
  max_yaw: 0.4
  step_up: 0.25
  step_down: 0.25
  swing_clearance: 0.08
  # Rounded reach: a full 0.40 m stride straight ahead, 0.40 m apart straight out, but not both
  # at once (beyond the nominal width the target stays inside the quarter ellipse through them).
  reach_shape: ellipse
  # Forward reach shrinks with the rise / drop: 0.40 m on the level, 0.28 m at |dz| = 0.25 m
  # (linear; 0.342 m at a 0.12 m stair riser). The MuJoCo step expert fell on 0.365 m step-ups
  # of 0.12 m (stairs_box) and on 0.40 m steps onto stones 4 cm up (0.381 m allowed now).
  forward_at_max_rise: 0.28
  # Comfortable step length: the search pays for forward steps beyond it (SearchParams.w_long),
  # so the full 0.40 m stride is planned only where the terrain needs it (gaps, stones).
  comfort_forward: 0.30
  # The swing foot's own rise / drop, lift-off to touch-down: at most 0.16 m, so 0.12 m stairs are
  # climbed step-to (a swing from the floor onto the second tread, +0.24 m over 0.60 m, landed
  # 66 mm long in MuJoCo and fell).
  max_swing_rise: 0.16
  # Swings rising / dropping 0.11 m or more (0.12 m stair risers; not the stones' 0.10 m of
  # bullet_dodge, whose plans and runs stay as they were) take 1.6 s instead of 1.0 s and travel at
  # most 0.45 m, so stairs are climbed step-to all the way. The step expert climbs 0.12 m stairs
  # at 1.2-1.6 s per step and falls at 1.0 s (the 0.4 s trailing swing's toe hits the riser);
  # stairs_box with these: all three treads with the box (13 of 14 steps), fall at 29.8 s on the
  # landing from a 0.64 m swing tread 2 -> landing (+0.12 m) without the stride limit.
  high_step_rise: 0.11
  high_step_duration: 1.6
  max_high_stride: 0.45
  # Steps down by 0.11 m or more travel at most 0.35 m, so a trailing foot that stands well back
  # from an edge first steps up to it (step-to) before stepping down: a 0.45 m swing from 0.20 m
  # behind a stair's edge caught the nosing with its heel (stairs_up_down, Session 19).
  max_down_stride: 0.35

mujoco:
  timestep: 0.002
  integrator: implicitfast
  collision: {contype: 2, conaffinity: 1}
  friction: [1.0, 0.005, 0.0001]
  floor_size: 50.0
