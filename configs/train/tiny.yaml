# A smoke run: two workers, one episode each, two iterations, small nets (the tests use it).
role: student
iterations: 2
workers: 2
episodes_per_worker: 1
network: {encoder: [32], decoder: [32], critic: [32], latent: 4}
ppo: {minibatch: 64, epochs: 1}
ld: {warmup_iterations: 1, bc_steps: 3, final_steps: 2, final_batch: 32}
dagger: {buffer: 5000}
curriculum: {kinds: {stand: 1.0}, episode_time: 0.6}
eval: {every: 2, episodes: 1}
