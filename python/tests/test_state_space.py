"""Model.state_space(rho) against Model.simulate at that frozen parameter with scipy.signal.dlsim:
the 'standard' form (xi = z - L u~, B = G + F L, D = D + H L) reproduces the simulation once the
dropped P u~_{k+1} term is added back; the 'advanced_input' form is exact as it stands."""
import warnings

import numpy as np
import pytest
from scipy import signal

import snaprom
from conftest import rel_err

# dlsim and the library's recursion run the same linear system in different operation orders over
# ~200 steps of stable models: round-off only. 1e-10 relative leaves ~10^5 ulp.
TOL = 1e-10


@pytest.fixture(scope="module")
def bmd(dataset):
    return snaprom.fit(dataset, method="bmd", order=6)


def inputs(model, T, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(T)
    return np.column_stack([0.02 * np.sin(0.05 * (i + 1) * t) + 0.005 * rng.standard_normal(T)
                            for i in range(model.nu)])


@pytest.mark.parametrize("rho", [40.0, 36.5])  # a grid point and an interpolated model
def test_dlsim_equals_simulate(bmd, rho):
    T = 200
    u = inputs(bmd, T, 3)
    z0 = np.linspace(-1e-3, 1e-3, bmd.nz)
    y = bmd.simulate(rho, u, z0=z0)

    with pytest.warns(snaprom.SnapromWarning, match="p_dropped"):
        A, B, C, D, dt = bmd.state_space(rho)
    assert dt == bmd.dt > 0 and A.shape == (bmd.nz, bmd.nz) and D.shape == (bmd.ny, bmd.nu)
    sf = bmd.standard_form(rho)
    assert not sf.exact and sf.p_norm > 0
    ut = u - sf.ubar
    ut_next = np.vstack([ut[1:], ut[-1:]])  # the simulator holds the last input
    _, ys, _ = signal.dlsim(signal.dlti(A, B, C, D, dt=dt), ut, x0=sf.initial_state(z0, u[0]))
    assert rel_err(ys + sf.ybar + ut_next @ sf.P.T, y) <= TOL
    # the dropped term matters on this model (the comparison above is not vacuous)
    assert rel_err(ys + sf.ybar, y) > 1e-6

    ex = bmd.standard_form(rho, variant="advanced_input")
    assert ex.exact and ex.A.shape == (bmd.nz + bmd.nu,) * 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Aa, Ba, Ca, Da, _ = bmd.state_space(rho, variant="advanced_input")
    _, ya, _ = signal.dlsim((Aa, Ba, Ca, Da, dt), ut_next, x0=ex.initial_state(z0, u[0]))
    assert rel_err(ya + ex.ybar, y) <= TOL


def test_without_algebraic_terms_the_standard_form_is_exact(dataset):
    m = snaprom.fit(dataset, method="iorom", order=5, algebraic=False)
    rho, T = 45.0, 150
    u = inputs(m, T, 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        A, B, C, D, dt = m.state_space(rho)
    sf = m.standard_form(rho)
    assert sf.exact and sf.P.size == 0
    lm = m.local_model(2)
    _, ys, _ = signal.dlsim((A, B, C, D, dt), u - sf.ubar, x0=np.zeros(m.nz))
    assert rel_err(ys + sf.ybar, m.simulate(rho, u)) <= TOL
    assert np.array_equal(m.state_space(50.0)[0], lm["F"])


def test_bank_only_at_grid_points(dataset):
    bank = snaprom.fit(dataset, method="admdc", order=4)
    A, B, C, D, dt = bank.state_space(40.0)
    assert np.array_equal(A, bank.local_model(1)["F"])
    with pytest.raises(snaprom.InputError, match="not a grid point of this admdc bank"):
        bank.state_space(35.0)
