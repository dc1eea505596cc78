"""A CasADi function called through a buffer gives what the ordinary call gives, to the bit."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from auv_dock_guidance.core.buffered import BufferedFunction


@pytest.fixture(scope="module")
def rosenbrock() -> ca.Function:
    """A small constrained NLP with a parameter, solved by sqpmethod."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
    nlp = {"x": x, "p": p, "f": (1 - x[0]) ** 2 + p * (x[1] - x[0] ** 2) ** 2, "g": x[0] + x[1]}
    opts = {"qpsol": "qrqp", "print_time": False, "print_header": False, "print_status": False}
    opts["print_iteration"] = False
    opts["qpsol_options"] = {"print_iter": False, "print_header": False}
    return ca.nlpsol("s", "sqpmethod", nlp, opts)


def test_a_solve_through_the_buffer_is_the_ordinary_call_to_the_bit(
    rosenbrock: ca.Function,
) -> None:
    args = {"x0": [-1.0, 2.0], "p": 100.0, "lbg": -np.inf, "ubg": 1.5}
    expected = rosenbrock(**args)
    expected_stats = rosenbrock.stats()
    buffered = BufferedFunction(rosenbrock)
    out, stats = buffered(**args)
    for name in rosenbrock.name_out():
        assert np.array_equal(out[name], np.asarray(expected[name]).ravel(), equal_nan=True), name
    assert stats["iter_count"] == expected_stats["iter_count"] > 0
    _, stats_again = buffered(**args)
    # calls and times of one solve each, as the ordinary call's stats count them
    assert stats["n_call_nlp_fg"] == stats_again["n_call_nlp_fg"] == expected_stats["n_call_nlp_fg"]
    assert stats["success"] and stats["return_status"] == expected_stats["return_status"]


def test_left_out_inputs_take_their_defaults_and_outputs_are_fresh(rosenbrock: ca.Function) -> None:
    buffered = BufferedFunction(rosenbrock)
    first, _ = buffered(x0=[0.0, 0.0], p=1.0)  # lbx, ubx, lbg, ubg: -inf / inf
    second, _ = buffered(x0=[0.0, 0.0], p=1.0, ubg=1.0)
    assert np.allclose(first["x"], [1.0, 1.0], atol=1e-6)  # the unconstrained optimum
    assert second["x"].sum() == pytest.approx(1.0)  # x0 + x1 <= 1 active
    assert np.array_equal(
        second["x"], np.asarray(rosenbrock(x0=[0.0, 0.0], p=1.0, ubg=1.0)["x"]).ravel()
    )
    assert not np.shares_memory(first["x"], second["x"])


def test_positional_inputs_and_bad_inputs() -> None:
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y")
    f = ca.Function("f", [x, y], [ca.dot(x, x) * y])
    buffered = BufferedFunction(f)
    out, _ = buffered(np.array([1.0, 2.0, 3.0]), 2.0)
    assert out["o0"][0] == float(f([1.0, 2.0, 3.0], 2.0)) == 28.0
    with pytest.raises(ValueError, match="input i0 has 2 values, not 3"):
        buffered([1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="no input q"):
        buffered([1.0, 2.0, 3.0], 1.0, q=1.0)
    with pytest.raises(ValueError, match="is sparse"):
        BufferedFunction(ca.Function("g", [x], [ca.diag(x)]))
