"""Tests of the Python module ase (run by ctest as python/pytest, PYTHONPATH = the build's
python/ directory, ASE_SOURCE_DIR = the repository). Each result is checked against
something computed here independently: an OUTPUT4 file parsed in Python, the rational
approximation evaluated with numpy, eigenvalues of the exported state space, the exact
flutter speed of the typical section."""

import os
import threading

import numpy as np
import pytest

import ase

SRC = os.environ.get("ASE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(SRC, "examples", "data")
FLYER = os.path.join(DATA, "free-flyer.json")
TS3 = os.path.join(SRC, "examples", "models", "typical-section-3dof-control.json")


def read_op4_ascii(path):
    """A minimal, independent reader of dense ASCII OUTPUT4 (the layout ase and NASTRAN
    write: header NCOL NROW FORM TYPE NAME FORMAT, then per column ICOL IROW NW and the
    values in 16- or 23-character fields; a column ICOL = NCOL + 1 ends the matrix)."""
    with open(path) as f:
        lines = f.read().splitlines()
    out, i = [], 0
    while i < len(lines):
        h = lines[i]
        ncol, nrow, _, typ = (int(h[j:j + 8]) for j in range(0, 32, 8))
        name = h[32:40].strip()
        width = 23 if "E23" in lines[i] else 16
        cplx = typ in (3, 4)
        m = np.zeros((nrow, ncol), dtype=complex if cplx else float)
        i += 1
        while True:
            icol, irow, nw = (int(x) for x in lines[i].split())
            i += 1
            vals = []
            while len(vals) < nw:
                s = lines[i]
                vals += [float(s[j:j + width]) for j in range(0, len(s), width) if s[j:j + width].strip()]
                i += 1
            if icol > ncol:
                break
            v = np.array(vals)
            if cplx:
                v = v[0::2] + 1j * v[1::2]
            m[irow - 1:irow - 1 + len(v), icol - 1] = v
        out.append((name, m))
    return out


@pytest.fixture(scope="module")
def flyer():
    return ase.read_model(FLYER)


def test_read_model_matches_an_independent_op4_parse(flyer):
    mats = read_op4_ascii(os.path.join(DATA, "free-flyer.op4"))
    names = [n for n, _ in mats]
    assert names[:5] == ["MHH", "KHH", "BHH", "MHC", "DKBEND"] and names.count("QHH") == 34
    assert (flyer.nh, flyer.nc, flyer.ng, flyer.nl) == (10, 1, 1, 0)
    np.testing.assert_array_equal(flyer.M, mats[0][1])
    np.testing.assert_array_equal(flyer.K, mats[1][1])
    np.testing.assert_array_equal(flyer.B, mats[2][1])
    np.testing.assert_array_equal(flyer.Mhc, mats[3][1])
    q = [m for n, m in mats if n == "QHH"]
    assert flyer.Q.shape == (17, 10, 12) and flyer.Q.dtype == np.complex128
    # the model picks the first Mach number (occurrences 0..16) and negates NASTRAN's sign
    for l in range(17):
        np.testing.assert_array_equal(flyer.Q[l], -q[l])
    m06 = ase.read_model(os.path.join(DATA, "free-flyer-m06.json"))
    for l in range(17):
        np.testing.assert_array_equal(m06.Q[l], -q[17 + l])
    # Prandtl-Glauert between the blocks, to the 9 printed digits
    ratio = np.sqrt(1 - 0.3**2) / np.sqrt(1 - 0.6**2)
    big = np.abs(q[5]) > 1e-6 * np.abs(q[5]).max()
    np.testing.assert_allclose(q[17 + 5][big], ratio * q[5][big], rtol=1e-8)
    # round-off where terms should be zero: many entries below 1e-12 of the largest, not all 0
    tiny = np.abs(np.array(q)) < 1e-12 * np.abs(np.array(q)).max()
    assert np.count_nonzero(tiny & (np.array(q) != 0)) > 100
    assert [s.name for s in flyer.sensors] == ["pitch_rate", "tip_acceleration"]
    assert flyer.sensors[0].kind == "velocity" and flyer.sensors[0].phi.shape == (10,)


def test_fit_matrices_reproduce_the_fit_and_the_table(flyer):
    f = ase.fit_minimum_state(flyer.table, 4, steady_match=False, max_iterations=100)
    assert f.status in ("ok", "not_converged")
    assert f.aero_states == 4 and f.R.shape == (4,) and np.all(f.R < 0)
    assert f.A0.shape == (10, 12) and f.D.shape == (10, 4) and f.E.shape == (4, 12)
    k = flyer.k
    # Eq. (3.2) evaluated here with numpy: A0 + A1 p + A2 p^2 + D (p I - R)^-1 E p, p = ik
    mine = np.array([f.A0 + f.A1 * (1j * kk) + f.A2 * (1j * kk) ** 2
                     + f.D @ np.linalg.solve(1j * kk * np.eye(4) - np.diag(f.R), f.E) * (1j * kk) for kk in k])
    np.testing.assert_allclose(f.evaluate(k), mine, rtol=0, atol=1e-12 * np.abs(mine).max())
    # the reported error is the distance to the table (uniform weights)
    err = np.sqrt(np.sum(np.abs(mine - flyer.Q) ** 2))
    assert err == pytest.approx(f.error, rel=1e-6)
    assert f.relative_error == pytest.approx(err / np.sqrt(np.sum(np.abs(flyer.Q) ** 2)), rel=1e-6)
    # the steady match (3.17): A0 = Re Q at the lowest k, which stands for k = 0 (0.001 here)
    s = ase.fit_minimum_state(flyer.table, 4)
    np.testing.assert_allclose(s.A0, flyer.Q[0].real, rtol=0, atol=1e-12 * np.abs(flyer.Q[0]).max())
    assert "lowest tabulated k = 0.001" in s.message
    assert s.relative_error == pytest.approx(ase.fit(flyer).relative_error, rel=1e-12)  # the model's rfa fit
    r = ase.fit_roger(flyer.table, np.array([-0.1, -0.5, -2.0]), steady_match=False)
    assert r.aero_states == r.R.size and set(np.round(r.R, 12)) == {-0.1, -0.5, -2.0}
    mine = np.array([r.A0 + r.A1 * (1j * kk) + r.A2 * (1j * kk) ** 2
                     + r.D @ np.linalg.solve(1j * kk * np.eye(r.R.size) - np.diag(r.R), r.E) * (1j * kk) for kk in k])
    np.testing.assert_allclose(r.evaluate(k), mine, rtol=0, atol=1e-12 * np.abs(mine).max())
    assert r.relative_error < 0.1


def test_typical_section_flutter_speed_is_the_exact_one():
    # 2-DOF typical section (a = -0.2, x_a = 0.1, mu = 20, r_a^2 = 0.24, w_h/w_a = 0.4) with a flap:
    # exact Theodorsen flutter speed U/(b w_a) = 2.18391 (k-method on the exact aerodynamics)
    p = ase.read_model(TS3)
    r = ase.analyze(p)
    assert r.flutter.validation.validated
    v = r.flutter.open_loop.first_flutter_velocity
    assert v == pytest.approx(2.18391, rel=2e-5)
    assert r.flutter.pk.first_flutter_velocity == pytest.approx(v, rel=1e-3)
    assert r.margins[0].status == "ok"
    assert [o.name for o in r.gust.outputs] == ["pitch"] and r.gust.outputs[0].rms > 0
    assert r["flutter"]["open_loop"]["first_flutter_velocity"] == v
    assert r.to_dict()["flutter"]["open_loop"]["first_flutter_velocity"] == v


def test_problem_from_numpy_gives_the_model_files_answer(flyer):
    p = ase.Problem(M=flyer.M, K=flyer.K, k=flyer.k, Q=flyer.Q, semichord=flyer.semichord,
                    velocities=flyer.velocities, density=flyer.density, B=flyer.B, Mhc=flyer.Mhc, ng=1,
                    sensors=[ase.Sensor(s.name, s.kind, s.phi) for s in flyer.sensors],
                    actuators=[ase.Actuator(a.name, a.a1, a.a2, a.a3) for a in flyer.actuators],
                    gains=flyer.gains, n_dev=flyer.n_dev, name="from numpy")
    p.steady_match = flyer.steady_match
    p.lag_count = flyer.lag_count
    a = ase.validated_flutter(flyer)
    b = ase.validated_flutter(p)
    assert a.validation.validated and b.validation.validated
    assert b.open_loop.first_flutter_velocity == a.open_loop.first_flutter_velocity
    assert b.closed_loop.first_flutter_velocity == a.closed_loop.first_flutter_velocity


@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")
def test_state_space_eigenvalues_bracket_the_flutter_speed(flyer):
    # the problem's own fit, swept without validation, against the exported A's eigenvalues
    p = ase.read_model(FLYER)
    p.validate_flutter = False
    r = ase.analyze(p, margins=False, gust=False)
    vf = r.flutter.open_loop.first_flutter_velocity
    assert vf is not None and 20 < vf < 300

    def growth(V):
        s = ase.state_space(p, V)
        lam = np.linalg.eigvals(s.A)
        lam = lam[np.abs(lam) > 1e-6 * np.abs(lam).max()]  # the rigid-body roots near 0
        return lam.real.max(), s

    below, s = growth(0.99 * vf)
    above, _ = growth(1.01 * vf)
    assert below < 0 < above
    assert s.A.shape[0] == s.B.shape[0] == len(s.state_names)
    assert s.input_names[0] == "flap" and s.output_names == ["pitch_rate", "tip_acceleration"]
    sig = pytest.importorskip("scipy.signal")
    sys = s.to_scipy()
    w = np.array([1.0, 10.0])
    _, h = sig.freqresp(sig.StateSpace(s.A, s.B[:, [0]], s.C[[0], :], s.D[[0], [0]]), w)
    mine = [(s.C[0] @ np.linalg.solve(1j * ww * np.eye(s.A.shape[0]) - s.A, s.B[:, 0]) + s.D[0, 0]) for ww in w]
    # scipy goes through a transfer function (polynomial coefficients): agreement to 1e-6
    np.testing.assert_allclose(h, mine, rtol=1e-6)
    assert sys.A.shape == s.A.shape


def test_errors_carry_the_library_message():
    with pytest.raises(ase.InvalidInput, match="no-such-file.json"):
        ase.read_model("no-such-file.json")
    with pytest.raises(ValueError, match=r"ase.Problem: argument 'K' must be 2 x 2; found 3 x 3"):
        ase.Problem(M=np.eye(2), K=np.eye(3), k=np.array([0.0, 1.0]), Q=np.zeros((2, 2, 2), complex),
                    semichord=1.0, velocities=np.array([1.0, 2.0]), density=1.0)
    with pytest.raises(ase.InvalidInput, match="one matrix per k"):
        ase.AeroTable(np.array([0.0, 1.0]), np.zeros((3, 2, 2), complex), 1.0, 2)
    p = ase.read_model(TS3)
    p.velocities = np.array([1.0, -2.0])
    with pytest.raises(ase.InvalidInput):
        ase.analyze(p)


def test_progress_callback_and_its_exceptions():
    p = ase.read_model(TS3)
    events = []
    ase.analyze(p, margins=False, gust=False, progress=lambda *a: events.append(a))
    stages = [e[0] for e in events if e[3] == "begin"]
    assert stages and all(any(e[0] == s and e[3] == "end" and e[1] == 1.0 for e in events) for s in stages)

    def boom(*a):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        ase.analyze(p, margins=False, gust=False, progress=boom)


def test_gil_is_released_during_the_analysis():
    p = ase.read_model(TS3)
    done = threading.Event()
    count = [0]

    def run():
        ase.analyze(p)
        done.set()

    t = threading.Thread(target=run)
    t.start()
    while not done.is_set():
        count[0] += 1
    t.join()
    # with the GIL held for the whole call this loop could not run while the analysis does
    assert count[0] > 1000
