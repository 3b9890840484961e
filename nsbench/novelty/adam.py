"""Adam for the autoencoders, step for step torch.optim.Adam's on CPU tensors (its single-tensor
path: no weight decay, amsgrad, maximize or capturable), in torch's own ops.

Why not torch.optim.Adam itself: torch's Optimizer imports torch._dynamo on its first use, 1.4 s
of every AE run's start-up on 2 cores (measured 2026-12-24), for a compiler an AE of this size
never uses. tests/novelty/test_adam.py checks every step bit for bit against torch.optim.Adam,
and that state dicts pass between the two either way (checkpoints written with torch's load here).
"""

from __future__ import annotations

import torch


class Adam:
    """The part of torch.optim.Adam's interface the scorers use: param_groups, state (per
    parameter: step, exp_avg, exp_avg_sq, as torch keeps them), zero_grad, step, state_dict."""

    def __init__(self, params, lr: float = 1e-3, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8):
        self.param_groups = [{"params": list(params), "lr": float(lr), "betas": tuple(betas), "eps": float(eps)}]
        self.state: dict[torch.Tensor, dict[str, torch.Tensor]] = {}

    def zero_grad(self) -> None:
        for p in self.param_groups[0]["params"]:
            p.grad = None  # torch's default (set_to_none)

    @torch.no_grad()
    def step(self) -> None:
        group = self.param_groups[0]
        lr, (beta1, beta2), eps = group["lr"], group["betas"], group["eps"]
        for p in group["params"]:
            if p.grad is None:
                continue
            state = self.state.get(p)
            if not state:  # torch's initial state: a float32 step count on the CPU, zero moments
                state = self.state[p] = {"step": torch.tensor(0.0, dtype=torch.float32),
                                         "exp_avg": torch.zeros_like(p, memory_format=torch.preserve_format),
                                         "exp_avg_sq": torch.zeros_like(p, memory_format=torch.preserve_format)}
            grad, exp_avg, exp_avg_sq = p.grad, state["exp_avg"], state["exp_avg_sq"]
            state["step"] += 1
            exp_avg.lerp_(grad, 1 - beta1)
            exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
            step = state["step"].item()
            bias_correction1 = 1 - beta1**step
            bias_correction2 = 1 - beta2**step
            denom = (exp_avg_sq.sqrt() / bias_correction2**0.5).add_(eps)
            p.addcdiv_(exp_avg, denom, value=-(lr / bias_correction1))

    def state_dict(self) -> dict:
        """torch.optim's layout: state by parameter index, the hyperparameters with the indices
        (with the options this Adam never takes at their off values: torch's Adam loads it too)."""
        group = self.param_groups[0]
        index = {id(p): i for i, p in enumerate(group["params"])}
        return {"state": {index[id(p)]: dict(s) for p, s in self.state.items()},
                "param_groups": [{**{k: v for k, v in group.items() if k != "params"},
                                  "weight_decay": 0.0, "amsgrad": False, "maximize": False,
                                  "params": list(range(len(group["params"])))}]}

    def load_state_dict(self, state_dict: dict) -> None:
        """This class's state dict or torch.optim.Adam's (a checkpoint written before this class):
        its lr, betas and eps, and each parameter's state, copied."""
        group, saved = self.param_groups[0], state_dict["param_groups"][0]
        group.update(lr=float(saved["lr"]), betas=tuple(saved["betas"]), eps=float(saved["eps"]))
        params = dict(zip(saved["params"], group["params"]))
        self.state = {params[i]: {k: v.clone() for k, v in s.items()} for i, s in state_dict["state"].items()}
