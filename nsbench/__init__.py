"""nsbench: novelty-guided evolution strategies on MuJoCo, as in Ramamurthy et al. (IJCNN 2020)."""

__version__ = "0.1.0"
