"""NonlinearROM.solve_static fails clearly: a bounded number of Newton solves, an error naming the
increment and the load factor, no creeping towards a limit point, no jump to another branch.

References: closed-form equilibria and limit loads of one-mode ROMs.  A softening quadratic
F_int = k q - c q^2 is bounded by its limit load k^2 / 4c (at q = k / 2c): no equilibrium exists
beyond it.  A softening cubic k q - c q^3 has its limit load (2k/3) sqrt(k / 3c) at
q = sqrt(k / 3c); beyond it the only real root lies on the far, unstable branch (tangent < 0).
"""

import numpy as np
import pytest

from simulator.rom.model import NonlinearROM, RomNonConvergenceError
from simulator.rom.polynomial import monomial_tables

K, C = 4.0, 2.0  # linear and softening stiffness of the one-mode ROMs


def _one_mode_rom(E2: float, E3: float) -> NonlinearROM:
    t = monomial_tables(1)
    return NonlinearROM.build(np.ones((6, 1)), np.ones((1, 6)) / 6, np.eye(1), [[K]],
                              np.full((1, t.n_quad), E2), np.full((1, t.n_cubic), E3),
                              np.zeros(0, int), np.zeros((1, 3)))


QUADRATIC_LIMIT = K * K / (4 * C)
ONE_G = QUADRATIC_LIMIT / 50  # the wing carries 50 g before its limit load


@pytest.mark.parametrize("as_callable", [False, True])
def test_100_times_the_1g_lift_raises_within_a_bounded_number_of_newton_solves(as_callable):
    """1 g converges (four increments, the closed-form root); 100 g is twice the limit load:
    RomNonConvergenceError naming the increment and the load factors, after at most the
    solver's max_newton_solves Newton solves, with the last converged load factor at or below
    the limit point lam = 0.5."""
    rom = _one_mode_rom(-C, 0.0)

    def load(scale):
        return (lambda q: np.array([scale * ONE_G])) if as_callable else np.array([scale * ONE_G])

    sol = rom.solve_static(load(1.0))
    assert sol.q[0] == pytest.approx((K - np.sqrt(K * K - 4 * C * ONE_G)) / (2 * C), rel=1e-9)
    assert sol.newton_solves == 4 and len(sol.load_factors) == 4
    cap = 100
    with pytest.raises(RomNonConvergenceError,
                       match=r"increment \d+ \(load factor [0-9.e+-]+ -> [0-9.e+-]+\)") as err:
        rom.solve_static(load(100.0), max_newton_solves=cap)
    e = err.value
    assert 1 <= e.newton_solves <= cap
    assert f"{e.newton_solves} Newton solves" in str(e)
    assert 0.0 < e.load_factor <= 0.5 < e.attempted_load_factor


def test_a_jump_past_the_limit_point_to_the_unstable_branch_is_refused():
    """Softening cubic at 1.3 x its limit load: a root exists, on the unstable branch; the
    solver refuses it (the tangent determinant changed sign) instead of returning it."""
    rom = _one_mode_rom(0.0, -C)
    limit = 2 * K / 3 * np.sqrt(K / (3 * C))
    stable = rom.solve_static(np.array([0.9 * limit]))
    assert 0.0 < stable.q[0] < np.sqrt(K / (3 * C))
    assert K * stable.q[0] - C * stable.q[0] ** 3 == pytest.approx(0.9 * limit, rel=1e-9)
    with pytest.raises(RomNonConvergenceError, match="limit or bifurcation point|did not converge"):
        rom.solve_static(np.array([1.3 * limit]))


def test_newton_solves_are_capped():
    """A hardening Duffing load that needs twelve Newton solves (four cut increments first) is
    stopped at max_newton_solves = 5, and the error says so."""
    rom = _one_mode_rom(0.0, +C)
    sol = rom.solve_static(np.array([1e3]), max_iter=6)
    assert sol.newton_solves > 5
    with pytest.raises(RomNonConvergenceError, match="max_newton_solves=5") as err:
        rom.solve_static(np.array([1e3]), max_iter=6, max_newton_solves=5)
    assert err.value.newton_solves == 5


def test_increments_grow_back_after_cuts():
    """After the first increment had to be cut four times, the following ones double back to the
    nominal 1/4: at most n_increments + max_bisections + 1 increments in all (a step that never
    grew back would take 64), the solution the closed-form root of K q + C q^3 = 1e3."""
    rom = _one_mode_rom(0.0, +C)
    sol = rom.solve_static(np.array([1e3]), max_iter=6, n_increments=4, max_bisections=6)
    steps = np.diff(np.concatenate([[0.0], sol.load_factors]))
    assert steps[0] < 0.25 and steps[-1] == pytest.approx(0.25)
    assert np.all(np.diff(steps) >= -1e-12)
    assert len(steps) <= 4 + 6 + 1
    roots = np.roots([C, 0.0, K, -1e3])
    assert sol.q[0] == pytest.approx(roots[np.abs(roots.imag) < 1e-12].real[0], rel=1e-9)


def test_two_modes_past_their_limit_point_together_are_refused():
    """Two uncoupled softening cubics loaded alike at 1.3 x the limit load: the far roots of both
    have a negative tangent, so the determinant of the tangent keeps its sign there; the solver
    counts the eigenvalues with a negative real part and refuses the jump.  Below the limit load
    (0.9 x) it returns the closed-form stable root of each."""
    t = monomial_tables(2)
    E3 = np.zeros((2, t.n_cubic))
    for i in range(2):
        E3[i, [k for k, m in enumerate(t.cubic) if list(m) == [i, i, i]][0]] = -C
    rom = NonlinearROM.build(np.ones((6, 2)), np.ones((2, 6)) / 6, np.eye(2), K * np.eye(2),
                             np.zeros((2, t.n_quad)), E3, np.zeros(0, int), np.zeros((1, 3)))
    limit = 2 * K / 3 * np.sqrt(K / (3 * C))
    stable = rom.solve_static(np.full(2, 0.9 * limit))
    assert np.all((0.0 < stable.q) & (stable.q < np.sqrt(K / (3 * C))))
    assert np.allclose(K * stable.q - C * stable.q ** 3, 0.9 * limit, rtol=1e-9)
    with pytest.raises(RomNonConvergenceError, match="limit or bifurcation point|did not converge"):
        rom.solve_static(np.full(2, 1.3 * limit))
