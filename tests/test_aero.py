"""Coefficient tables and the quasi-steady force law."""

import math

import numpy as np
import pytest

from icegallop.aero.qst import Aerodynamics
from icegallop.aero.table import CoefficientTable, load_table
from icegallop.errors import TableError
from icegallop.fem.structure import build_structure

from .lines import make_line, write_table


def _table_text(rows):
    return "angle_deg,cd,cl,cm\n" + "\n".join(",".join(str(v) for v in r) for r in rows)


CIRCLE = [(a, 1.0, 0.1 * math.sin(math.radians(a)), 0.0) for a in range(-180, 180, 10)]


@pytest.mark.parametrize(("rows", "problem"), [
    (CIRCLE[:-8], "does not cover the circle"),
    ([*CIRCLE[:5], CIRCLE[4], *CIRCLE[5:]], "repeated"),
    ([CIRCLE[1], CIRCLE[0], *CIRCLE[2:]], "not increasing"),
    ([*CIRCLE[:3], (CIRCLE[3][0], "nan", 0.0, 0.0), *CIRCLE[4:]], "not finite"),
    ([*CIRCLE[:3], (CIRCLE[3][0], -0.2, 0.0, 0.0), *CIRCLE[4:]], "negative drag"),
    ([*CIRCLE, (180, 1.5, 0.0, 0.0)], "not periodic"),
    ([(a * 2, *r[1:]) for a, *_ in CIRCLE for r in [CIRCLE[0]]], "more than one turn"),
    (CIRCLE[:5], "at least 8"),
])
def test_bad_tables_are_refused_with_the_reason(rows, problem):
    with pytest.raises(TableError, match=problem):
        CoefficientTable.from_text(_table_text(rows), "t")


def test_missing_column_and_garbage():
    with pytest.raises(TableError, match="missing column 'cm'"):
        CoefficientTable.from_text("angle_deg,cd,cl\n0,1,0\n", "t")
    with pytest.raises(TableError, match="line 3: cl = 'x'"):
        CoefficientTable.from_text("angle_deg,cd,cl,cm\n0,1,0,0\n10,1,x,0\n", "t")


def test_errors_give_the_line_of_the_file_whatever_the_check():
    # comments and blank lines count: the parse error and the validation error of the same
    # file name the same numbering (line 5 is the second data row)
    head = "# measured 2026\n\nangle_deg,cd,cl,cm\n"
    with pytest.raises(TableError, match="line 5: cd = 'oops'"):
        CoefficientTable.from_text(head + "-180,1,0,0\n-170,oops,0,0\n", "t")
    rows = "".join(f"{a},{-0.1 if a == -170 else 1.0},0,0\n" for a in range(-180, 180, 10))
    with pytest.raises(TableError, match=r"negative drag .*\(line 5\)"):
        CoefficientTable.from_text(head + rows, "t")
    rows = "".join(f"{a},1.0,0,0\n" for a in [-180, -170, -170, *range(-160, 180, 10)])
    with pytest.raises(TableError, match="repeated at line 6"):
        CoefficientTable.from_text(head + rows, "t")


def test_a_table_over_0_to_360_degrees_is_wrapped_not_refused():
    # the same curves given over 0..360 and over -180..180 are the same table
    a = np.arange(0.0, 360.0, 5.0)
    cl = np.sin(np.radians(a)) + 0.3 * np.cos(2 * np.radians(a))
    wrapped = (a + 180.0) % 360.0 - 180.0
    t1 = CoefficientTable.from_arrays(a, 1.0 + 0 * a, cl, 0 * a)
    order = np.argsort(wrapped)
    t2 = CoefficientTable.from_arrays(wrapped[order], 1.0 + 0 * a, cl[order], 0 * a)
    np.testing.assert_array_equal(t1.angle_deg, t2.angle_deg)
    probe = np.linspace(-400.0, 400.0, 97)
    np.testing.assert_array_equal(t1.evaluate(probe)[1], t2.evaluate(probe)[1])
    # both ends of the turn given (0 and 360) are one point, and must agree
    t3 = CoefficientTable.from_arrays(np.r_[a, 360.0], np.r_[1.0 + 0 * a, 1.0],
                                      np.r_[cl, cl[0]], np.r_[0 * a, 0.0])
    np.testing.assert_array_equal(t3.cl, t1.cl)
    with pytest.raises(TableError, match="not periodic"):
        CoefficientTable.from_arrays(np.r_[a, 360.0], np.r_[1.0 + 0 * a, 1.0],
                                     np.r_[cl, cl[0] + 0.5], np.r_[0 * a, 0.0])


def test_spline_is_periodic_and_smooth():
    t = load_table("denhartog-synthetic")
    # interpolates the data, wraps around, and has a continuous slope at the seam
    _cd, cl, _cm = t.evaluate(t.angle_deg)
    np.testing.assert_allclose(cl, t.cl, atol=1e-12)
    np.testing.assert_allclose(t.evaluate(170.0 + 360.0)[1], t.evaluate(170.0)[1], atol=1e-12)
    eps = 1e-7
    for a0 in (t.angle_deg[0], t.angle_deg[7], 180.0):
        left = np.array(t.slope(a0 - eps))
        right = np.array(t.slope(a0 + eps))
        np.testing.assert_allclose(left, right, atol=1e-5)  # C¹ at knots and the seam
    # slope of cl = -0.8 sin 2α is -1.6 per radian at 0 (spline error ~ h⁴ ≈ 1e-6)
    assert t.slope(0.0)[1] == pytest.approx(-1.6, rel=1e-3)


@pytest.mark.parametrize("n", [2, 3, 9, 72])
def test_periodic_spline_is_scipys(n):
    # the tables' own periodic spline against scipy's CubicSpline(bc_type="periodic"), on
    # uneven knots: the same arithmetic step for step, so bit for bit (a round-off change
    # in the force law would move an unsettled run's amplitudes)
    from scipy.interpolate import CubicSpline

    from icegallop.aero.table import periodic_spline

    rng = np.random.default_rng(n)
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    knots = np.r_[a - a[0], 2.0 * np.pi]
    values = rng.normal(size=(n, 3))
    coef = periodic_spline(knots, values)
    for j in range(3):
        ref = CubicSpline(knots, np.r_[values[:, j], values[0, j]], bc_type="periodic").c.T
        np.testing.assert_array_equal(coef[:, j, :], ref)


@pytest.fixture(scope="module")
def aero_bundle(tmp_path_factory):
    p = tmp_path_factory.mktemp("tab") / "asym.csv"
    write_table(p, lambda a: 1.1 + 0.3 * np.cos(a) - 0.2 * np.cos(2 * a),
                lambda a: 0.5 * np.sin(2 * a) + 0.3 * np.cos(a) - 0.1,
                lambda a: 0.08 * np.sin(a) - 0.05 * np.cos(3 * a))
    line = make_line(subconductors=4, separation=0.4, element_length=25.0,
                     ice={"angle": 12.0, "coefficients": str(p)})
    st = build_structure(line)
    return line, st, Aerodynamics.of(line, st)


def test_jacobians_equal_finite_differences(aero_bundle):
    _, st, aero = aero_bundle
    rng = np.random.default_rng(5)
    u = rng.normal(scale=0.4, size=(st.n_nodes, 6))
    u[:, 3] *= 4.0  # large twist
    u[:, 4:] *= 0.2
    v = rng.normal(scale=2.0, size=u.shape)
    Q, dQdq, dQdv = aero.jacobians(u, v, 17.0)
    np.testing.assert_allclose(Q, aero.forces(u, v, 17.0), atol=1e-14)
    h = 1e-6  # central differences, error ~h² · Q''' ≈ 1e-12 relative
    for j in (1, st.n_nodes // 2):
        for c in range(6):
            d = np.zeros_like(u)
            d[j, c] = h
            fq = (aero.forces(u + d, v, 17.0) - aero.forces(u - d, v, 17.0))[j] / (2 * h)
            fv = (aero.forces(u, v + d, 17.0) - aero.forces(u, v - d, 17.0))[j] / (2 * h)
            np.testing.assert_allclose(dQdq[j, :, c], fq, atol=1e-7 * np.abs(dQdq[j]).max())
            np.testing.assert_allclose(dQdv[j, :, c], fv, atol=1e-7 * np.abs(dQdv[j]).max())


def test_force_law_directions_and_lever_arms(aero_bundle):
    line, st, aero = aero_bundle
    u = st.zeros()
    v = st.zeros()
    U = 12.0
    Q = aero.forces(u, v, U)
    j = st.n_nodes // 2
    q = 0.5 * line.air.density * U**2
    D = line.conductor.diameter
    t = load_table(line.ice.coefficients)
    cd, cl, cm = t.evaluate(line.ice.angle)  # horizontal wind: α = ice angle
    trib = st.tributary_length[j]
    # 4 identical sub-conductors at rest: drag downwind, lift up, moment nose up = -x
    assert Q[j, 1] == pytest.approx(4 * q * D * cd * trib, rel=1e-12)
    assert Q[j, 2] == pytest.approx(4 * q * D * cl * trib, rel=1e-12)
    assert Q[j, 3] == pytest.approx(-4 * q * D**2 * cm * trib, abs=1e-12)
    # a bundle plunging down sees the wind from below: α grows (Den Hartog's convention)
    v[j, 2] = -1.0
    Qd = aero.forces(u, v, U)
    alpha = math.degrees(math.atan2(1.0, U))
    Vr2 = U**2 + 1.0
    cd2, cl2, _ = t.evaluate(line.ice.angle + alpha)
    expect_z = 0.5 * line.air.density * Vr2 * D * trib * 4 * (
        cd2 * math.sin(math.radians(alpha)) + cl2 * math.cos(math.radians(alpha)))
    assert Qd[j, 2] == pytest.approx(expect_z, rel=1e-10)
    # a rotating bundle: sub-conductors move differently, so the aerodynamic torque about
    # the centre changes (Taruishi & Matsumiya 2023)
    v[j] = 0.0
    v[j, 3] = 0.5
    Qr = aero.forces(u, v, U)
    assert abs(Qr[j, 3] - Q[j, 3]) > 1e-3 * abs(Q[j, 1]) * 0.28
