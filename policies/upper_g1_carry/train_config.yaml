role: upper
variant: ldppo
seed: 5
iterations: 40
workers: 1
episodes_per_worker: 4
threads: 1
checkpoint_every: 1
init: upper_g1
arms: expert
network:
  encoder:
  - 128
  - 64
  decoder:
  - 128
  - 64
  critic:
  - 128
  - 64
  latent: 8
  init_log_std: -3.5
  max_log_std: 0.0
  max_offset: 8.0
  residual: true
ppo:
  reward_scale: 0.05
  gamma: 0.99
  lam: 0.95
  clip: 0.2
  value_clip: 0.2
  value_coef: 1.0
  entropy_coef: 0.0
  desired_kl: 0.01
  lr: 0.0001
  lr_bounds:
  - 1.0e-05
  - 0.001
  epochs: 2
  minibatch: 512
  max_grad_norm: 1.0
ld:
  alpha: 0.9
  beta: 0.0
  teacher_prior: 0.001
  warmup_iterations: 2
  bc_epochs: 4
  bc_steps: 80
  bc_lr: 0.0005
  final_steps: 3000
  final_batch: 1024
dagger:
  buffer: 400000
  expert_prob:
  - 0.3
  - 0.0
  decay_iterations: 10
  segment:
  - 0.4
  - 1.6
  drop_before_fall: 0.3
  action_noise: 0.0
  label_every: 1
curriculum:
  kinds:
    upper: 0.5
    carry: 0.5
  upper_while:
    stand: 0.3
    walk: 0.3
    step: 0.4
  episode_time: 16.0
  widen_iterations: 1
  speed:
  - 0.15
  - 0.6
  height:
  - 0.68
  - 0.78
  pitch: 0.3
  roll: 0.1
  yaw: 0.5
  hand_offset: 0.08
  reset_noise: 1.0
  friction:
  - 1.0
  - 1.0
  link_mass:
  - 1.0
  - 1.0
  gains:
  - 1.0
  - 1.0
  push_prob: 0.1
  push_force: 60.0
rewards:
  weights:
    alive: 1.0
    velocity: 1.0
    posture: 0.5
    foothold: 2.0
    hand_pose: 1.0
    imitation: 1.0
    action_rate: 0.05
    torque: 1.0e-05
    foot_slip: 0.1
    fall: 20.0
eval:
  every: 5
  episodes: 1
