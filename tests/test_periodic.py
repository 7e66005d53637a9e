"""Periodic orbits: tangent of the discrete map, Floquet multipliers, agreement with the time
domain, continuation from the Hopf point, bifurcation bookkeeping, errors and results."""

import json
import math

import numpy as np
import pytest

from icegallop.analysis import periodic as P
from icegallop.analysis.energy import energy_balance
from icegallop.analysis.periodic.continuation import _bifurcations
from icegallop.analysis.periodic.orbits import cycle_guess, same_orbit
from icegallop.analysis.periodic.shooting import Context
from icegallop.analysis.timedomain import SimulationSettings, simulate
from icegallop.errors import CaseError, ConvergenceError
from icegallop.io.jsonable import jsonable
from icegallop.models import as_model

from .lines import make_line, write_table

WIND = 2.2  # m/s: the 2-loop vertical mode gallops (onset 1.48 m/s), 0.19 m amplitude


@pytest.fixture(scope="module")
def line(tmp_path_factory):
    # one unstable mode with a saturating lift (CL = −sin α + 20 sin³α) and light damping
    # (0.5 %), as in test_energy.py::test_time_domain_settles_on_the_energy_method_limit_cycle
    p = write_table(tmp_path_factory.mktemp("t") / "cubic.csv", lambda a: 0.02 + 0 * a,
                    lambda a: -1.0 * np.sin(a) + 20.0 * np.sin(a) ** 3, lambda a: 0 * a)
    return make_line(element_length=10.0, ice={"coefficients": p},
                     damping={"frequencies": [0.2, 1.0], "ratios": [0.005, 0.005]})


@pytest.fixture(scope="module")
def energy(line):
    return energy_balance(line, [0.0, WIND])  # with the Floquet verdict of every cycle


@pytest.fixture(scope="module")
def energy_cycle(energy):
    (mode,) = [m for m in energy.modes if m.label == "2-loop vertical"]
    return energy.cycle(mode.label, 1), float(mode.gamma[-1])


@pytest.fixture(scope="module")
def settled(line, energy_cycle):
    # started on the energy method's cycle, which is within 0.5 % of the true one, the run
    # has settled after 900 s (the approach decays by e in ~300 s)
    ce, gamma = energy_cycle
    g = cycle_guess(ce, gamma, "energy")
    s = SimulationSettings(duration=900.0, dt=0.01, perturbation=0.0)
    return simulate(line, WIND, s, initial=(g.u, g.v))


@pytest.fixture(scope="module")
def orbit(line, settled):
    return P.periodic_orbit(line, WIND, start=settled)


def test_tangent_equals_finite_differences_of_the_step_map_and_of_the_flow(line, energy_cycle):
    ce, gamma = energy_cycle
    g = cycle_guess(ce, gamma, "energy")
    ctx = Context(as_model(line), P.OrbitSettings())
    span = ctx.flow(WIND)
    rng = np.random.default_rng(0)
    du = rng.standard_normal(span.free.shape) * span.free
    dv = rng.standard_normal(span.free.shape) * span.free
    h = 1e-4  # [m, m/s] along unit-sized directions
    for steps, period, tol in ((1, 0.01, 1e-7), (322, g.period, 2e-6)):
        traj = span.trajectory(g.u, g.v, period, steps)
        DU, DV = traj.propagate(du[None], dv[None], period_column=True)
        up, vp = span.flow(g.u + h * du, g.v + h * dv, period, steps)
        um, vm = span.flow(g.u - h * du, g.v - h * dv, period, steps)
        # central differences: truncation (h²/6)|Φ'''| ~ 3e-7 relative over a period (1e-8
        # for one step); the step tolerances (1e-12 m) add 1e-12/h = 1e-8; observed 1e-8 for
        # a step, 3e-7 to 5e-7 for the period
        for fd, exact in (((up - um) / (2 * h), DU[0]), ((vp - vm) / (2 * h), DV[0])):
            assert np.abs(fd - exact).max() <= tol * np.abs(exact).max()
        if steps > 1:  # ∂Φ/∂T by the chain rule through Δt = T/N
            hT = h * period
            up, vp = span.flow(g.u, g.v, period + hT, steps)
            um, vm = span.flow(g.u, g.v, period - hT, steps)
            for fd, exact in (((up - um) / (2 * hT), DU[1]), ((vp - vm) / (2 * hT), DV[1])):
                assert np.abs(fd - exact).max() <= tol * np.abs(exact).max()


def test_stable_orbit_is_the_settled_time_domain_limit_cycle(orbit, settled):
    td = settled.summary()
    quarter = orbit.stations["quarter"]
    # the quarter span is near the antinode of the 2-loop mode; the run approaches the cycle
    # exponentially and is within 0.1 % after 900 s (observed 0.06 % after 1200 s from 40 %
    # above), so 1 % tests the cycle, not the approach
    assert quarter["vertical_ptp_m"] == pytest.approx(td["quarter"]["vertical_ptp_m"], rel=0.01)
    assert quarter["horizontal_ptp_m"] == pytest.approx(td["quarter"]["horizontal_ptp_m"],
                                                        rel=0.01)
    # midspan is a node of the 2-loop mode: millimetres there, where the run still carries
    # decaying traces of other modes; both must be small against the quarter-span motion
    assert orbit.stations["mid"]["vertical_ptp_m"] < 0.01 * quarter["vertical_ptp_m"]
    assert td["mid"]["vertical_ptp_m"] < 0.01 * quarter["vertical_ptp_m"]
    # the tail spectrum (225 s, Hann window, parabolic peak) resolves 0.05 % of 0.31 Hz
    assert orbit.frequency_hz == pytest.approx(td["quarter"]["frequency_hz"], rel=0.002)
    # Floquet: the trivial multiplier is 1 up to the trapezoidal map's departure from a flow
    # (observed 2e-12 here, 1e-6 for the stiffer benchmark), all others strictly inside
    assert abs(orbit.trivial_multiplier - 1.0) < 1e-6
    assert orbit.stable and orbit.max_floquet_modulus < 1.0 - orbit.margin
    assert orbit.unstable_multipliers == 0
    assert orbit.started_from == "time_domain"


def test_energy_cycles_are_orbits_but_only_the_saturated_mode_is_stable(line, settled, orbit):
    # at 2.2 m/s the energy method has a limit cycle for the 2-loop and for the 1-loop
    # vertical mode (onsets 1.48 and 1.78 m/s); both are periodic orbits of the full model
    res = P.periodic_orbits(line, WIND, starts=(settled, "energy"))
    assert not res.failures
    two, one = res.orbits  # stable first
    assert res.duplicates[0] == ["energy:2-loop vertical"]
    # the same fixed point of the same map: the periods agree to the shooting tolerance
    assert two.period == pytest.approx(orbit.period, rel=1e-8) and two.stable
    # the 1-loop cycle does not saturate the 2-loop mode, which still grows on it: one
    # complex pair outside the unit circle (observed |μ| = 1.007, far beyond the margin 1e-8)
    assert one.started_from == "energy:1-loop vertical" and not one.stable
    assert one.unstable_multipliers == 2
    mu = one.nontrivial_multipliers[0]
    assert abs(mu.imag) > 0.1 and abs(mu) > 1.0 + 100 * one.margin


def test_floquet_multipliers_along_the_energy_method_cycles(line, energy):
    # linearised along the prescribed cycles x_s + γ Re(φ e^{iωt}) themselves: on the 1-loop
    # vertical cycle the 2-loop mode grows, as on the true 1-loop orbit (|μ| = 1.0072 there);
    # the 2-loop cycle, within 0.5 % of the true orbit, lets nothing grow
    two = P.cycle_floquet(line, energy.cycle("2-loop vertical", 1))
    one = P.cycle_floquet(line, energy.cycle("1-loop vertical", 1))
    assert two.outside() == 0 and two.max_modulus < 1.0
    assert one.outside() == 2  # a complex pair beyond 1 + 1e-3
    # the cycles differ from the orbits by their amplitude error (0.4 %) and their shape
    # (modal basis): the growth of the 2-loop mode agrees to 1e-3
    assert one.max_modulus == pytest.approx(1.0072, abs=1e-3)
    # the verdicts the energy method reports: the growing pair of the 1-loop cycle lies
    # outside the cycle's own plane (it is the 2-loop mode), the 2-loop cycle can exist
    assert two.verdict() == "can exist" and one.verdict() == "other modes grow"
    grow = one.growing()
    assert grow.size == 2 and np.all(one.own_fraction[grow] < 0.5)
    judged = {c.label: c.verdict for c in energy.cycles_at(1)}
    assert judged == {"2-loop vertical": "can exist", "1-loop vertical": "other modes grow"}


def test_hopf_and_energy_starts_reach_the_same_orbit(line):
    # just above the onset (1.48 m/s) the branch from the Hopf point and the energy method's
    # cycle lead to one orbit
    hopf = P.periodic_orbit(line, 1.6, start="hopf", mode="2-loop vertical")
    energy = P.periodic_orbit(line, 1.6, start="energy", mode="2-loop vertical")
    assert hopf.started_from == "hopf:2-loop vertical" and hopf.stable
    assert same_orbit(hopf, energy)
    assert hopf.period == pytest.approx(energy.period, rel=1e-8)


def test_period_error_is_that_of_the_trapezoidal_rule(line, orbit):
    # halving Δt (N → 2N) shortens the period by the trapezoidal rule's elongation
    # (ωΔt)²/12 at Δt minus that at Δt/2; the cycle is nearly linear (0.19 m on a 400 m span)
    fine = P.periodic_orbit(line, WIND, start=orbit, settings=P.OrbitSettings(dt=0.005))
    w = 2 * math.pi / orbit.period
    dt = orbit.time[1]
    expect = (w * dt) ** 2 / 12 * (1 - 0.25)
    assert orbit.period / fine.period - 1 == pytest.approx(expect, rel=0.05)
    # the amplitude has an O((ωΔt)²) error too, and moves by little more (observed 1.3e-4)
    assert fine.stations["quarter"]["vertical_ptp_m"] == pytest.approx(
        orbit.stations["quarter"]["vertical_ptp_m"], rel=5e-4)


@pytest.fixture(scope="module")
def branch(line):
    cont = P.ContinuationSettings(max_points=3)
    return P.orbit_branches(line, (1.0, 2.0), modes=["2-loop vertical"], continuation=cont)


def test_branch_leaves_the_onset_at_zero_amplitude(line, branch):
    from icegallop.analysis.stability import stability

    stab = stability(line, np.arange(1.0, 2.01, 0.25))
    onset = next(m.onset_speed for m in stab.modes if m.label == "2-loop vertical")
    (b,) = branch.branches
    assert b.hopf.speed == pytest.approx(onset, abs=0.01)  # the refined and the grid onset
    # the first two cycles have amplitudes 0.02 and 0.05 m along the Hopf mode; a Hopf
    # bifurcation has U − U_H ∝ amplitude²: extrapolate to zero amplitude
    (u1, e1), (u2, e2) = [(p.wind, a) for p, a in zip(b.points, (0.02, 0.05), strict=False)]
    u0 = (u1 * e2**2 - u2 * e1**2) / (e2**2 - e1**2)
    assert u0 == pytest.approx(onset, abs=0.05)
    assert u0 == pytest.approx(b.hopf.speed, abs=0.005)  # the fit's curvature error
    # supercritical: the branch grows with the speed and is stable
    assert u1 > b.hopf.speed and u2 > u1 and b.stable.all()
    # the cycle is born with the frequency of the critical mode (nonlinear shift: O(ε²))
    assert 1 / b.points[0].period == pytest.approx(b.hopf.frequency_hz, rel=2e-3)


def test_bifurcations_are_classified_by_where_the_multiplier_crosses():
    def point(wind, period, mods):
        mu = np.array(mods, dtype=complex)
        out = int(np.sum(np.abs(mu) > 1.0 + 1e-6))
        return P.BranchPoint(wind=wind, period=period, stable=out == 0,
                             max_floquet_modulus=float(np.abs(mu).max()),
                             unstable_multipliers=out, multipliers=mu, trivial_multiplier=1.0,
                             margin=1e-6, stations={}, span_max={}, state=None, velocity=None)

    pd = [point(10.0, 2.0, [-0.9, 0.5]), point(11.0, 2.1, [-1.1, 0.5])]
    ns = [point(10.0, 2.0, [0.6 + 0.7j, 0.6 - 0.7j]), point(12.0, 2.0, [0.7 + 0.8j, 0.7 - 0.8j])]
    fold = [point(10.0, 2.0, [0.9]), point(11.0, 2.1, [1.1]), point(10.5, 2.2, [1.3])]
    hopf = P.HopfPoint("m", 9.0, 0.5, None, 0.1, None)
    ys = [np.array([0.0, p.period, p.wind]) for p in fold]
    ys[1][0] = ys[2][0] = 1.0  # the state moves on while the speed turns back
    (a,) = _bifurcations(0, P.Branch("m", hopf, pd, ""), [None] * 2)
    # linear in |μ| − 1: |μ| = 0.9 at 10 m/s and 1.1 at 11 m/s cross at 10.5 m/s
    assert (a.type, a.change, a.speed, a.period) == ("period_doubling", "loss", 10.5, 2.05)
    (b,) = _bifurcations(0, P.Branch("m", hopf, ns, ""), [None] * 2)
    r0, r1 = abs(0.6 + 0.7j), abs(0.7 + 0.8j)
    assert b.type == "neimark_sacker" and b.speed == pytest.approx(10 + 2 * (1 - r0) / (r1 - r0))
    (c,) = _bifurcations(0, P.Branch("m", hopf, fold, ""), ys)
    assert c.type == "fold" and 10.5 < c.speed < 11.5


def test_non_convergent_shooting_says_what_it_tried(line, orbit):
    start = (orbit.state, orbit.velocity, 1.3 * orbit.period)  # a period 30 % off
    # one Newton step allowed: either it is taken and the residual is still large, or the
    # line search finds no decrease along it; the message says which, and from where
    with pytest.raises(ConvergenceError, match=r"Newton iterations [01], residual .* from a "
                                               r"start at 4\.18.* wind 2\.2 m/s") as exc:
        P.periodic_orbit(line, WIND, start=start, settings=P.OrbitSettings(max_iterations=1))
    assert exc.value.iterations <= 1 and exc.value.residual > 1e-3
    rest = (orbit.static_state, 0 * orbit.velocity, orbit.period)
    with pytest.raises(ConvergenceError, match="static equilibrium"):
        P.periodic_orbit(line, WIND, start=rest)


def test_bad_inputs_are_refused(line, orbit):
    with pytest.raises(CaseError, match="wind"):
        P.periodic_orbit(line, -1.0, start=orbit)
    with pytest.raises(CaseError, match="trapezoidal"):
        P.OrbitSettings(scheme="hht")
    with pytest.raises(CaseError, match="start"):
        P.periodic_orbit(line, WIND, start="somewhere")
    with pytest.raises(CaseError, match="speeds"):
        P.orbit_branches(line, (3.0, 2.0))


def test_result_interface(orbit):
    d = json.loads(json.dumps(jsonable(orbit.to_dict()), allow_nan=False))
    assert set(d["stations"]) == {"quarter", "mid"}
    assert set(d["stations"]["mid"]) == {"vertical_ptp_m", "horizontal_ptp_m",
                                         "rotation_ptp_deg"}
    for key in ("period_s", "frequency_hz", "stable", "max_floquet_modulus", "started_from",
                "span_max", "multipliers"):
        assert key in d
    # the envelope's maximum is at least the station values
    assert d["span_max"]["vertical_ptp_m"] >= d["stations"]["quarter"]["vertical_ptp_m"]
    ds = orbit.to_xarray()
    assert ds["vertical"].sizes == {"station": 2, "time": orbit.time.size}
    assert float(ds["vertical"].sel(station="quarter").max()
                 - ds["vertical"].sel(station="quarter").min()) == pytest.approx(
        d["stations"]["quarter"]["vertical_ptp_m"])
    # tensions and support reactions over the period: at t = 0 the tension at a support is
    # the axial force of the orbit's restart state there, and the summary is the history's
    from icegallop.fem import mesh as fe

    assert set(d["tensions"]) == {"support1", "support2", "quarter", "mid"}
    assert set(d["reactions"]) == {"support1", "support2"}
    site = orbit.model.tension_sites[0]
    t0 = fe.internal_force(orbit.model.mesh, np.ascontiguousarray(orbit.state))[1]
    hist = orbit.loads.tensions[site.name][:, 0]
    assert hist[0] == pytest.approx((t0[site.strings] @ site.weights.T)[0], rel=1e-9)
    row = d["tensions"][site.name]["subconductors"][0]
    assert row["ptp_n"] == pytest.approx(np.ptp(hist)) and row["ptp_n"] > 0
    assert d["reactions"]["support1"]["longitudinal"]["mean_n"] < 0
    assert ds["tension"].sizes == {"tension_site": 4, "entry": 1, "time": orbit.time.size}
    from matplotlib.figure import Figure

    assert isinstance(orbit.plot(), Figure)
    assert orbit.diagnostics.converged and orbit.diagnostics.counters["newton_iterations"] >= 0


def test_branch_result_interface(line, branch):
    d = json.loads(json.dumps(jsonable(branch.to_dict()), allow_nan=False))
    (b,) = d["branches"]
    assert b["label"] == "2-loop vertical" and len(b["points"]) == 3
    for key in ("wind_m_s", "period_s", "stable", "max_floquet_modulus", "stations",
                "span_max", "multipliers"):
        assert key in b["points"][0]
    assert d["bifurcations"] == []  # one stable, supercritical branch near its onset
    ds = branch.to_xarray()
    assert ds.sizes["point"] == 3
    np.testing.assert_allclose(ds["wind"], [p["wind_m_s"] for p in b["points"]])
    # a branch point restarts its orbit: the same map (its own steps per period) from the
    # converged state needs no Newton step; as (state, velocity, period) at most one
    p = branch.branches[0].points[-1]
    o = P.periodic_orbit(line, p.wind, start=p)
    assert o.diagnostics.counters["shooting_iterations"] == 0 and o.period == p.period
    o = P.periodic_orbit(line, p.wind, start=p.start)
    assert o.diagnostics.counters["shooting_iterations"] <= 1
    assert o.period == pytest.approx(p.period, rel=1e-8)
    from matplotlib.figure import Figure

    assert isinstance(branch.plot(), Figure)


def test_orbits_command(line, tmp_path):
    # the command line over the same single conductor: JSON in the documented shape, the
    # stable cycle found from the energy method's start, and a clean failure below onset
    from click.testing import CliRunner

    from icegallop.cli import main
    from icegallop.io.case import case_to_toml

    case = tmp_path / "single.toml"
    case.write_text(case_to_toml(line))
    r = CliRunner().invoke(main, ["orbits", str(case), "--wind", str(WIND), "--starts",
                                  "energy", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["case"] == line.name and d["wind_m_s"] == WIND
    keys = {"period_s", "frequency_hz", "stable", "max_floquet_modulus", "started_from",
            "stations", "span_max"}
    for o in d["orbits"]:
        assert keys <= set(o) and set(o["stations"]) == {"mid", "quarter"}
        assert set(o["stations"]["quarter"]) == {"vertical_ptp_m", "horizontal_ptp_m",
                                                 "rotation_ptp_deg"}
        assert o["tensions"]["support1"]["subconductors"][0]["ptp_n"] > 0
    stable = [o for o in d["orbits"] if o["stable"]]
    assert len(stable) == 1 and stable[0]["started_from"] == "energy:2-loop vertical"
    assert stable[0]["frequency_hz"] == pytest.approx(1 / stable[0]["period_s"])
    # below the onset (1.48 m/s) there is no cycle: exit status 1 and what was tried
    r = CliRunner().invoke(main, ["orbits", str(case), "--wind", "1.0", "--starts",
                                  "energy,time_domain"])
    assert r.exit_code == 1 and "no periodic orbit found at 1 m/s" in r.output
    r = CliRunner().invoke(main, ["orbits", str(case), "--wind", "2", "--speeds", "1:2:0.5"])
    assert r.exit_code == 2 and "--wind" in r.output


def test_merged_branches_are_numbered_as_one_call(branch):
    # the study follows each Hopf point's branch in its own process and merges them: the
    # branches in order, the second's bifurcations renumbered after the first's branches,
    # the Hopf points and failures listed together, the counters summed, the message that
    # of one call following both (a single call shares its cached flows between the
    # branches, so its points agree with separate calls to the corrector's tolerance, not
    # bit for bit)
    import dataclasses

    other = dataclasses.replace(branch, failures=[("3-loop vertical", "did not start")])
    merged = P.merge_branches([branch, other])
    assert merged.branches == branch.branches + other.branches
    n = len(branch.branches)
    assert [b.branch for b in merged.bifurcations] == (
        [b.branch for b in branch.bifurcations] + [b.branch + n for b in other.bifurcations])
    assert merged.hopf == branch.hopf + other.hopf
    assert merged.failures == other.failures
    assert merged.diagnostics.converged == (branch.diagnostics.converged
                                            and other.diagnostics.converged)
    assert merged.diagnostics.counters["points"] == 2 * branch.diagnostics.counters["points"]
    assert merged.diagnostics.message.startswith(f"{2 * n} branches from "
                                                 f"{2 * len(branch.hopf)} Hopf points")
    with pytest.raises(ValueError, match="speed ranges"):
        P.merge_branches([branch, dataclasses.replace(branch, speed_range=(0.0, 1.0))])
