# @package _global_
# Hydra's basic launcher: grid points one after another in this process.
defaults:
  - override /hydra/launcher: basic
