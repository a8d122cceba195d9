# The shipped lower-body student: LD-PPO, DAgger-led, on stand / walk / step / upper-clip / carry episodes, beside the shipped arms policy and the upper expert.
role: student
variant: ldppo
seed: 3
iterations: 300
workers: 2
arms: [upper_g1, expert]
episodes_per_worker: 4
network: {encoder: [256, 128], decoder: [256, 128], critic: [256, 128], latent: 16, init_log_std: -4.0, max_log_std: -3.5}
ppo: {minibatch: 512, epochs: 2, lr: 3.0e-4}
ld: {alpha: 0.9, beta: 0.05, warmup_iterations: 2, bc_steps: 200, bc_lr: 1.0e-3, final_steps: 6000}
dagger: {buffer: 1000000, expert_prob: [0.9, 0.3], decay_iterations: 60, segment: [0.4, 1.6], action_noise: 0.02}
curriculum: {kinds: {stand: 0.15, walk: 0.35, step: 0.3, upper: 0.15, carry: 0.05}, upper_while: {stand: 1.0, walk: 1.0, step: 1.0}, episode_time: 12.0, widen_iterations: 30, speed: [0.15, 0.45]}
eval: {every: 5, episodes: 2}
