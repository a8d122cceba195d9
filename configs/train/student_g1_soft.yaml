# The lower-body student trained from scratch at the robot config's softer gains (legs kp 100 /
# kd 4, waist 150 / 4, ankles 150 / 3; Session 15): one run that goes from expert-led segments to
# the student acting alone, with flat step episodes sampled up to the step model's 0.40 m stride.
# policies/student_g1/TRAINING.md gives the commands and figures.
role: student
variant: ldppo
seed: 5
iterations: 230
workers: 2
arms: [upper_g1, expert]
episodes_per_worker: 4
network: {encoder: [256, 128], decoder: [256, 128], critic: [256, 128], latent: 16, init_log_std: -4.0, max_log_std: -3.5}
ppo: {minibatch: 512, epochs: 2, lr: 3.0e-4}
ld: {alpha: 0.9, beta: 0.05, warmup_iterations: 2, bc_steps: 150, bc_lr: 1.0e-3, final_steps: 6000}
dagger: {buffer: 1200000, expert_prob: [0.9, 0.1], decay_iterations: 80, segment: [0.4, 1.6], action_noise: 0.02}
curriculum: {kinds: {stand: 0.1, walk: 0.3, step: 0.4, upper: 0.1, carry: 0.1}, upper_while: {stand: 1.0, walk: 1.0, step: 1.0}, episode_time: 16.0, widen_iterations: 30, speed: [0.15, 0.45], step_forward: 0.40}
eval: {every: 5, episodes: 2}
