# kNN as the authors' code scored it (novelty_components/KNNNovelty.py, estimators.py).
sequential: true           # each member scored, then archived, before the next (+eps first)
zero_until_k: true         # novelty 0 until more than k behaviours were ever archived
