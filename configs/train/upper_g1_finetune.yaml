# Fine-tuning the shipped arms policy: its actor warm-started from policies/upper_g1, then DAgger on
# what it never saw — reaching, grasping and carrying boxes (the carry kind) and the clips while
# stepping — beside the clips while standing and walking it was trained on.
role: upper
variant: ldppo
seed: 5
init: upper_g1
iterations: 40
workers: 1
episodes_per_worker: 4
network: {encoder: [128, 64], decoder: [128, 64], critic: [128, 64], latent: 8, init_log_std: -3.5, max_offset: 8.0}
ppo: {minibatch: 512, epochs: 2, lr: 1.0e-4}
ld: {alpha: 0.9, beta: 0.0, warmup_iterations: 2, bc_steps: 80, bc_lr: 5.0e-4, final_steps: 3000}
dagger: {buffer: 400000, expert_prob: [0.3, 0.0], decay_iterations: 10, segment: [0.4, 1.6]}
curriculum: {kinds: {upper: 0.5, carry: 0.5}, upper_while: {stand: 0.3, walk: 0.3, step: 0.4}, episode_time: 16.0, widen_iterations: 1, push_prob: 0.1}
eval: {every: 5, episodes: 1}
