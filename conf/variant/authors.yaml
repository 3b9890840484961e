# @package _global_
# The authors' code (rajcscw/novelty-guided-rl at 612a1c7) as it ran, all at once, defects
# included (each named below and in docs/manual/replica.md's "paper text and the authors' code" table). The
# novelty keys come from variant_novelty/<kind>/authors.yaml, per-task settings from
# variant_task/authors_<env>.yaml.
variant:
  name: authors
es:
  update: authors          # DEFECT: every layer drawn so far stepped again with its last gradient
  ranks: authors           # DEFECT: ties take the rank of their last occurrence (a dict overwrite)
  centre_eval: after_update  # es_trainer.py run_epoch: theta is evaluated after its update; that return is
                             # logged, sets w, and its behaviour is archived before the next generation is scored
policy:
  stochastic: true         # Gaussian head, one sampled episode per evaluation (InvertedDoublePendulum:
                           # deterministic, variant_task/authors_inverted_double_pendulum.yaml)
  centre_action: sample    # the logged curve: one stochastic episode of theta
behavior:
  characteristic: authors  # squared centre-of-mass offset; pendulum body origins
  sampling: episode        # stride ceil(T/L) over the episode as it ran
