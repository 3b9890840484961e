"""The ES's optimisers: Adam step for step as torch.optim.Adam takes it, SGD as the paper's
update, and a state that resumes mid-run exactly."""

import numpy as np
import pytest
import torch

from nsbench.method.optim import OPTIMIZERS, SGD, Adam


def torch_adam_steps(grads, **kw):
    """The steps torch.optim.Adam takes for these gradients (float64; step = old - new)."""
    p = torch.zeros(grads[0].shape, dtype=torch.float64, requires_grad=True)
    opt = torch.optim.Adam([p], **kw)
    steps = []
    for g in grads:
        before = p.detach().clone()
        p.grad = torch.as_tensor(g, dtype=torch.float64)
        opt.step()
        steps.append((before - p.detach()).numpy())
    return steps


@pytest.mark.parametrize("kw", [{}, {"lr": 0.003, "betas": (0.5, 0.9), "eps": 1e-3}])
def test_adam_steps_as_torch_adam_does(kw):
    grads = list(np.random.default_rng(0).normal(size=(6, 5)) * np.array([1e-3, 1e-1, 1.0, 10.0, 100.0]))
    ours = Adam(**{"lr": 0.001, **kw})
    want = torch_adam_steps(grads, **{"lr": 0.001, **kw})
    for g, w in zip(grads, want):
        np.testing.assert_allclose(ours.step(g), w, rtol=1e-12, atol=1e-15)
    assert ours.t == 6


def test_the_defaults_are_the_papers_and_adams():
    assert SGD().lr == 0.01
    adam = Adam()
    assert (adam.lr, adam.betas, adam.eps) == (0.01, (0.9, 0.999), 1e-8)
    assert OPTIMIZERS == {"sgd": SGD, "adam": Adam}


def test_sgd_is_the_learning_rate_times_the_gradient_and_keeps_no_state():
    g = np.array([1.0, -2.0, 0.5])
    np.testing.assert_array_equal(SGD(0.1).step(g), 0.1 * g)
    assert SGD().state_dict() == {}
    SGD().load_state_dict({})


def test_adam_resumed_from_its_state_takes_the_same_steps():
    grads = list(np.random.default_rng(1).normal(size=(8, 4)))
    whole = Adam(0.01)
    steps = [whole.step(g) for g in grads]
    first = Adam(0.01)
    for g in grads[:3]:
        first.step(g)
    state = first.state_dict()
    resumed = Adam(0.01)
    resumed.load_state_dict(state)
    for g, s in zip(grads[3:], steps[3:]):
        np.testing.assert_array_equal(resumed.step(g), s)
    state["m"][:] = 99.0  # the state handed out is a copy, and so is the one loaded
    np.testing.assert_array_equal(first.step(grads[3]), steps[3])
    loaded = Adam(0.01)
    theirs = first.state_dict()
    loaded.load_state_dict(theirs)
    theirs["v"][:] = 99.0
    twin = Adam(0.01)
    twin.load_state_dict(first.state_dict())
    np.testing.assert_array_equal(loaded.step(grads[4]), twin.step(grads[4]))


def test_a_fresh_adams_state_loads_as_fresh():
    fresh = Adam(0.01)
    state = fresh.state_dict()
    assert state == {"m": None, "v": None, "t": 0}
    other = Adam(0.01)
    other.step(np.ones(3))
    other.load_state_dict(state)
    np.testing.assert_array_equal(other.step(np.full(3, 2.0)), Adam(0.01).step(np.full(3, 2.0)))
