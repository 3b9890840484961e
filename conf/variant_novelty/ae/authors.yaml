# The AE as the authors' code trained it (novelty_components/AENovelty.py).
mask: authors              # DEFECT: floor(sparsity Z) smallest units; on a batch, the union of every row's
archive_policy: first      # DEFECT: the first archive_size behaviours, frozen once full (behaviors[:1000])
loss: mse
batch_order: fixed         # passes over the archive in stored order ...
epochs_per_generation: 5   # ... 5 with 100 hidden units in their grid (1 only with 50)
reset_per_pass: true       # a fresh Adam for every pass
archive_order: mirrored    # every +eps member, every -eps member, then the centre (estimators.py _parse_obj_values)
