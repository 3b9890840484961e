"""The autoencoders' Adam: torch.optim.Adam's numbers bit for bit, its state dicts either way, and
an AE run that no longer imports torch._dynamo (the reason it exists)."""

import subprocess
import sys

import pytest
import torch

from nsbench.novelty.adam import Adam


def _model(seed: int) -> torch.nn.Module:
    torch.manual_seed(seed)
    return torch.nn.Sequential(torch.nn.Linear(5, 4), torch.nn.Sigmoid(), torch.nn.Linear(4, 5)).double()


def _train(model, opt, steps: int, g: torch.Generator | None = None) -> list[float]:
    """steps Adam steps on minibatches drawn from g (a fresh one from seed 1 if none): the losses."""
    g = g if g is not None else torch.Generator().manual_seed(1)
    losses = []
    for _ in range(steps):
        x = torch.randn(7, 5, dtype=torch.float64, generator=g)
        loss = ((model(x) - x) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    return losses


def _same(a: torch.nn.Module, b: torch.nn.Module) -> bool:
    return all(torch.equal(p, q) for p, q in zip(a.parameters(), b.parameters()))


@pytest.mark.parametrize("kw", [{}, {"lr": 0.03}, {"lr": 0.5, "betas": (0.5, 0.9), "eps": 1e-4}])
def test_every_step_is_torch_adams_bit_for_bit(kw):
    ours, theirs = _model(0), _model(0)
    a, t = Adam(ours.parameters(), **kw), torch.optim.Adam(theirs.parameters(), **kw)
    assert _train(ours, a, 60) == _train(theirs, t, 60)
    assert _same(ours, theirs)
    for p, q in zip(ours.parameters(), theirs.parameters()):
        assert set(a.state[p]) == set(t.state[q])
        for k in a.state[p]:
            assert a.state[p][k].dtype == t.state[q][k].dtype and torch.equal(a.state[p][k], t.state[q][k]), k


def test_a_parameter_without_a_gradient_is_left_alone_as_torch_leaves_it():
    ours, theirs = _model(0), _model(0)
    for m in (ours, theirs):
        m[2].bias.requires_grad_(False)
    a, t = Adam(ours.parameters(), lr=0.1), torch.optim.Adam(theirs.parameters(), lr=0.1)
    assert _train(ours, a, 5) == _train(theirs, t, 5) and _same(ours, theirs)
    assert ours[2].bias not in a.state and len(a.state) == len(t.state) == 3


@pytest.mark.parametrize("source,target", [("torch", "ours"), ("ours", "torch"), ("ours", "ours")])
def test_a_state_dict_resumes_in_either_class_to_the_unbroken_numbers(source, target):
    """A checkpoint written with torch.optim.Adam (nsbench before this class) resumes here to the
    same numbers, and the other way round."""
    make = {"torch": torch.optim.Adam, "ours": Adam}
    unbroken = _model(0)
    whole = _train(unbroken, make[source](unbroken.parameters(), lr=0.02), 20)

    g = torch.Generator().manual_seed(1)
    first = _model(0)
    opt = make[source](first.parameters(), lr=0.02)
    head = _train(first, opt, 12, g)
    saved = opt.state_dict()
    second = _model(5)
    second.load_state_dict(first.state_dict())
    resumed = make[target](second.parameters(), lr=0.9)  # the saved lr wins, as in torch
    resumed.load_state_dict(saved)
    tail = _train(second, resumed, 8, g)  # the unbroken run's minibatches after its 12th step
    assert head + tail == whole and _same(second, unbroken)


def test_an_ae_update_imports_no_torch_compiler():
    code = ("import sys, numpy as np\n"
            "from nsbench.novelty import AENovelty\n"
            "ae = AENovelty(dim=6, hidden=(4,), sparsity=0.5, archive_size=20, batch_size=5, seed=0)\n"
            "ae.add(np.random.default_rng(0).random((9, 6)))\n"
            "ae.update(); ae.load_state_dict(ae.state_dict()); ae.update()\n"
            "print('torch._dynamo' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "False"
