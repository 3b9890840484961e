# The long study (budget=long, 500 generations on HalfCheetah and Hopper): exploratory. Declared on
# 2026-12-23, after its runs (2026-12-21 to 2026-12-22), whose verdicts were announced as the runs
# arrived and whose Holm rule for missing rows changed after a one-row "fails": its verdicts describe
# these runs and confirm nothing. Its seeds are the quick study's 0-6: the two are not independent.
study: long
kind: exploratory
declared: "2026-12-23, after the runs"
budget: long
sweep: methods
tasks: [half_cheetah, hopper]
methods: [es, ns_knn, ns_ae, nsr_knn, nsr_ae]
seeds: [0, 1, 2, 3, 4, 5, 6]
alpha: 0.05
test: exact paired sign-flip
final: paper
delta:
  fraction: 0.1
  from: >-
    a tenth of the task's range: random is the generation-0 centre mean of this study's methods runs,
    reference the authors' ES final, both frozen here as numbers
  anchors:
    half_cheetah: {random: -138.6, reference: 2197}
    hopper: {random: 34.87, reference: 1273}
claims:
  "1": {a: [ns_ae], b: ns_knn, tasks: [half_cheetah, hopper]}
  "2a": {a: [nsr_knn, nsr_ae], b: es, tasks: [half_cheetah, hopper]}
  "2b": {a: [nsr_ae], b: nsr_knn, tasks: [half_cheetah, hopper]}
sequential: null
