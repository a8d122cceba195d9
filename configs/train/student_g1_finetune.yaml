# Fine-tuning the shipped student: its actor warm-started from policies/student_g1, then DAgger with the
# student acting almost throughout (long drifts, labelled), weighted to stepping and carrying.
role: student
variant: ldppo
seed: 4
init: student_g1
iterations: 90
workers: 2
arms: [upper_g1, expert]
episodes_per_worker: 4
network: {encoder: [256, 128], decoder: [256, 128], critic: [256, 128], latent: 16, init_log_std: -4.0, max_log_std: -3.5}
ppo: {minibatch: 512, epochs: 2, lr: 1.0e-4}
ld: {alpha: 0.9, beta: 0.0, warmup_iterations: 2, bc_steps: 200, bc_lr: 3.0e-4, final_steps: 6000}
dagger: {buffer: 1000000, expert_prob: [0.3, 0.05], decay_iterations: 20, segment: [0.4, 1.6], action_noise: 0.02}
curriculum: {kinds: {stand: 0.1, walk: 0.25, step: 0.4, upper: 0.1, carry: 0.15}, upper_while: {stand: 1.0, walk: 1.0, step: 1.0}, episode_time: 16.0, widen_iterations: 1, speed: [0.15, 0.45]}
eval: {every: 5, episodes: 2}
