name: upper_g1_carry
role: upper
format: onnx
file: policy.onnx
robot: g1
joints: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint,
  left_elbow_joint, left_wrist_roll_joint, left_wrist_pitch_joint, left_wrist_yaw_joint,
  right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint,
  right_elbow_joint, right_wrist_roll_joint, right_wrist_pitch_joint, right_wrist_yaw_joint]
q0: {left_shoulder_pitch_joint: 0.2, left_shoulder_roll_joint: 0.2, left_shoulder_yaw_joint: 0.0,
  left_elbow_joint: 0.6, left_wrist_roll_joint: 0.0, left_wrist_pitch_joint: 0.0,
  left_wrist_yaw_joint: 0.0, right_shoulder_pitch_joint: 0.2, right_shoulder_roll_joint: -0.2,
  right_shoulder_yaw_joint: 0.0, right_elbow_joint: 0.6, right_wrist_roll_joint: 0.0,
  right_wrist_pitch_joint: 0.0, right_wrist_yaw_joint: 0.0}
action_scale: {left_shoulder_pitch_joint: 0.25, left_shoulder_roll_joint: 0.25, left_shoulder_yaw_joint: 0.25,
  left_elbow_joint: 0.25, left_wrist_roll_joint: 0.25, left_wrist_pitch_joint: 0.25,
  left_wrist_yaw_joint: 0.25, right_shoulder_pitch_joint: 0.25, right_shoulder_roll_joint: 0.25,
  right_shoulder_yaw_joint: 0.25, right_elbow_joint: 0.25, right_wrist_roll_joint: 0.25,
  right_wrist_pitch_joint: 0.25, right_wrist_yaw_joint: 0.25}
pd:
  left_shoulder_pitch_joint: {kp: 60.0, kd: 1.5}
  left_shoulder_roll_joint: {kp: 60.0, kd: 1.5}
  left_shoulder_yaw_joint: {kp: 60.0, kd: 1.5}
  left_elbow_joint: {kp: 60.0, kd: 1.5}
  left_wrist_roll_joint: {kp: 60.0, kd: 1.5}
  left_wrist_pitch_joint: {kp: 60.0, kd: 1.5}
  left_wrist_yaw_joint: {kp: 60.0, kd: 1.5}
  right_shoulder_pitch_joint: {kp: 60.0, kd: 1.5}
  right_shoulder_roll_joint: {kp: 60.0, kd: 1.5}
  right_shoulder_yaw_joint: {kp: 60.0, kd: 1.5}
  right_elbow_joint: {kp: 60.0, kd: 1.5}
  right_wrist_roll_joint: {kp: 60.0, kd: 1.5}
  right_wrist_pitch_joint: {kp: 60.0, kd: 1.5}
  right_wrist_yaw_joint: {kp: 60.0, kd: 1.5}
sim: {timestep: 0.005, decimation: 4}
observation:
  history: 6
  terms:
  - {name: hand_target}
  - {name: joint_pos, joints: upper}
  - {name: joint_vel, joints: upper}
  - {name: last_action}
privileged:
  history: 1
  terms:
  - {name: hand_target}
  - {name: joint_pos, joints: upper}
  - {name: joint_vel, joints: upper}
  - {name: last_action}
  - {name: hand_pose}
  - {name: base_ang_vel}
  - {name: projected_gravity}
  - {name: base_lin_vel}
  - {name: ext_force}
recurrent: false
reset_method: reset
mode: dynamic
notes: 'LD-PPO variant ldppo, role upper; fine-tuned from upper_g1: trained 40 iterations,
  114737 samples, then 3000 final distillation steps on the aggregated buffer, 0.75
  h wall. Deployed with the student latent at its posterior mean (no sampling). policy.onnx
  holds the same graph.'
