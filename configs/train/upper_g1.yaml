# The shipped upper-body policy: LD-PPO on hand-pose clips (with random offsets) while standing and walking.
role: upper
variant: ldppo
seed: 2
iterations: 110
workers: 1
episodes_per_worker: 4
network: {encoder: [128, 64], decoder: [128, 64], critic: [128, 64], latent: 8, init_log_std: -2.5, max_offset: 8.0}
ppo: {minibatch: 512, epochs: 2, lr: 3.0e-4}
ld: {alpha: 0.9, beta: 0.05, warmup_iterations: 2, bc_steps: 80, bc_lr: 1.0e-3}
dagger: {buffer: 400000, expert_prob: [0.8, 0.0], decay_iterations: 30, segment: [0.4, 1.6]}
curriculum: {kinds: {upper: 1.0}, upper_while: {stand: 1.0, walk: 1.0}, episode_time: 10.0, widen_iterations: 20, push_prob: 0.1}
eval: {every: 5, episodes: 1}
