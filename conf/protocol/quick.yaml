# The quick study (budget=quick, 100 generations): exploratory. Declared on 2026-12-23, after its
# runs (made 2026-12-15 to 2026-12-22), whose seed count was raised 3 -> 5 -> 8 with results in view:
# its verdicts describe these runs and confirm nothing (analysis/protocol.py reads this file).
study: quick
kind: exploratory
declared: "2026-12-23, after the runs"
budget: quick
sweep: methods
tasks: [inverted_pendulum, inverted_double_pendulum, half_cheetah, hopper]
methods: [es, ns_knn, ns_ae, nsr_knn, nsr_ae]
seeds: [0, 1, 2, 3, 4, 5, 6, 7]
alpha: 0.05          # family-wise, each direction at alpha / 2, Holm within each claim's family
test: exact paired sign-flip
final: paper         # the mean centre-policy return over the last 10% of generations
delta:               # the smallest effect of interest, per task: fraction x |reference - random|
  fraction: 0.1
  from: >-
    a tenth of the task's range: random is the generation-0 centre mean of this study's methods runs,
    reference the authors' ES final (InvertedPendulum: clipped to 1 x 1000 steps), both frozen here as
    numbers so that they no longer move with the data
  anchors:
    inverted_pendulum: {random: 12.75, reference: 1000}
    inverted_double_pendulum: {random: 69.12, reference: 3700}
    half_cheetah: {random: -153.8, reference: 2197}
    hopper: {random: 33.89, reference: 1273}
claims:
  "1": {a: [ns_ae], b: ns_knn, tasks: [inverted_pendulum, half_cheetah, hopper]}
  "2a": {a: [nsr_knn, nsr_ae], b: es, tasks: [inverted_pendulum, inverted_double_pendulum, half_cheetah, hopper]}
  "2b": {a: [nsr_ae], b: nsr_knn, tasks: [inverted_pendulum, inverted_double_pendulum, half_cheetah, hopper]}
sequential: null
