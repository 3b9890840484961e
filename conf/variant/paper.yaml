# @package _global_
# The paper's text (the default): every option of nsbench/config/schema.py at its default.
variant:
  name: paper
