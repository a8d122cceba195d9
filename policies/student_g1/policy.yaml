name: student_g1
role: lower
format: onnx
file: policy.onnx
robot: g1
joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint,
  left_ankle_pitch_joint, left_ankle_roll_joint, right_hip_pitch_joint, right_hip_roll_joint,
  right_hip_yaw_joint, right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint,
  waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
q0: {left_hip_pitch_joint: -0.312, left_hip_roll_joint: 0.0, left_hip_yaw_joint: 0.0,
  left_knee_joint: 0.669, left_ankle_pitch_joint: -0.357, left_ankle_roll_joint: 0.0,
  right_hip_pitch_joint: -0.312, right_hip_roll_joint: 0.0, right_hip_yaw_joint: 0.0,
  right_knee_joint: 0.669, right_ankle_pitch_joint: -0.357, right_ankle_roll_joint: 0.0,
  waist_yaw_joint: 0.0, waist_roll_joint: 0.0, waist_pitch_joint: 0.0}
action_scale: {left_hip_pitch_joint: 0.25, left_hip_roll_joint: 0.25, left_hip_yaw_joint: 0.25,
  left_knee_joint: 0.25, left_ankle_pitch_joint: 0.25, left_ankle_roll_joint: 0.25,
  right_hip_pitch_joint: 0.25, right_hip_roll_joint: 0.25, right_hip_yaw_joint: 0.25,
  right_knee_joint: 0.25, right_ankle_pitch_joint: 0.25, right_ankle_roll_joint: 0.25,
  waist_yaw_joint: 0.25, waist_roll_joint: 0.25, waist_pitch_joint: 0.25}
pd:
  left_hip_pitch_joint: {kp: 300.0, kd: 6.0}
  left_hip_roll_joint: {kp: 300.0, kd: 6.0}
  left_hip_yaw_joint: {kp: 300.0, kd: 6.0}
  left_knee_joint: {kp: 300.0, kd: 6.0}
  left_ankle_pitch_joint: {kp: 150.0, kd: 3.0}
  left_ankle_roll_joint: {kp: 150.0, kd: 3.0}
  right_hip_pitch_joint: {kp: 300.0, kd: 6.0}
  right_hip_roll_joint: {kp: 300.0, kd: 6.0}
  right_hip_yaw_joint: {kp: 300.0, kd: 6.0}
  right_knee_joint: {kp: 300.0, kd: 6.0}
  right_ankle_pitch_joint: {kp: 150.0, kd: 3.0}
  right_ankle_roll_joint: {kp: 150.0, kd: 3.0}
  waist_yaw_joint: {kp: 300.0, kd: 6.0}
  waist_roll_joint: {kp: 300.0, kd: 6.0}
  waist_pitch_joint: {kp: 300.0, kd: 6.0}
sim: {timestep: 0.005, decimation: 4}
observation:
  history: 6
  terms:
  - {name: base_ang_vel}
  - {name: projected_gravity}
  - {name: command}
  - {name: joint_pos}
  - {name: joint_vel}
  - {name: last_action}
  - {name: phase_sin}
  - {name: phase_cos}
privileged:
  history: 1
  terms:
  - {name: base_ang_vel}
  - {name: projected_gravity}
  - {name: command}
  - {name: joint_pos}
  - {name: joint_vel}
  - {name: last_action}
  - {name: phase_sin}
  - {name: phase_cos}
  - {name: base_lin_vel}
  - {name: foot_contact_force_z}
  - {name: com_xy}
  - {name: ext_force}
  - {name: foot_pose}
  - {name: height_scan}
recurrent: false
reset_method: reset
mode: dynamic
notes: 'LD-PPO variant ldppo, role student; fine-tuned from student_g1: trained 155
  iterations, 931569 samples, then 6000 final distillation steps on the aggregated
  buffer, 2.56 h wall. Deployed with the student latent at its posterior mean (no
  sampling). policy.onnx holds the same graph.'
