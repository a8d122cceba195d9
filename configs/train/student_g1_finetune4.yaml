# Stage 4 of the student fine-tune: the stage-2 run (student_g1_finetune2.yaml, taken to iteration
# 155: the shipped student) resumed with this config in its run folder: stage 2's config with flat
# step episodes sampled up to the step model's 0.40 m stride (stage 2 sampled at most 0.30 m while
# the planner lays 0.375-0.40 m steps over stones and gaps), a larger share of stepping episodes,
# and the expert acting in 15 % of the segments so the episodes reach their later steps. Not
# shipped: on selection seeds it was level or worse on every course (TRAINING.md, "Stage 4").
# policies/student_g1/TRAINING.md gives the commands.
role: student
variant: ldppo
seed: 4
init: student_g1
iterations: 255
workers: 2
arms: [upper_g1, expert]
episodes_per_worker: 4
network: {encoder: [256, 128], decoder: [256, 128], critic: [256, 128], latent: 16, init_log_std: -4.0, max_log_std: -3.5}
ppo: {minibatch: 512, epochs: 2, lr: 1.0e-4}
ld: {alpha: 0.9, beta: 0.0, warmup_iterations: 2, bc_steps: 120, bc_lr: 3.0e-4, final_steps: 6000}
dagger: {buffer: 1000000, expert_prob: [0.3, 0.15], decay_iterations: 20, segment: [0.4, 1.6], action_noise: 0.02}
curriculum: {kinds: {stand: 0.05, walk: 0.15, step: 0.5, upper: 0.15, carry: 0.15}, upper_while: {stand: 1.0, walk: 1.0, step: 1.0}, episode_time: 20.0, widen_iterations: 1, speed: [0.15, 0.45], step_forward: 0.40}
eval: {every: 5, episodes: 2}
