"""The device kinds of the design search: interphase spacers and air-flow spoilers.

Their search vectors decode to devices a model takes (places every phase has, neighbouring
phases, stretches on the span's grid) and back from the journal's JSON to the same
devices; a spoiler with the ice's own table scores the line without devices bit for bit;
a rod between two identical phases hangs each as an added mass of half its own; a search
resumed computes nothing twice; the command names the option it refuses. On spans of 20 m
elements (or coarser) so that every search stays a few seconds.
"""

import dataclasses
import itertools
import json

import numpy as np
import pytest
from click.testing import CliRunner

from icegallop.analysis.static import static_wind
from icegallop.cli import main
from icegallop.errors import CaseError
from icegallop.io.case import case_to_toml, load_case
from icegallop.model.devices import Device
from icegallop.model.line import Phase
from icegallop.models import as_model
from icegallop.study.design import DesignProblem, _device_dict, design
from icegallop.study.design_space import adjacent_pairs, clamp_places, grid

SPEEDS = (10.0, 12.0, 14.0, 16.0, 18.0, 20.0)
CIRCUIT = "examples/three-phase-circuit.toml"


def _coarse(line, element=20.0):
    return dataclasses.replace(line, span=dataclasses.replace(line.span,
                                                              element_length=element))


@pytest.fixture(scope="module")
def coarse():
    return _coarse(load_case("benchmark"))


@pytest.fixture(scope="module")
def circuit():
    """The example's vertical circuit A, B, C on 20 m elements, without its devices."""
    from pathlib import Path

    line = load_case(Path(__file__).parents[1] / CIRCUIT)
    return dataclasses.replace(_coarse(line), devices=())


def _vectors(problem, n=40, seed=1):
    """The corners of the search box and ``n`` points inside it (indices whole)."""
    lo, hi = np.array(problem.bounds()).T
    rng = np.random.default_rng(seed)
    xs = [lo, hi, *list(lo + (hi - lo) * rng.random((n, lo.size)))]
    ints = np.array(problem.integrality())
    return [np.where(ints, np.round(x), x) for x in xs]


def _round_trip(d: Device) -> Device:
    # as the journal keeps it and the verification and the result read it back
    return Device(**json.loads(json.dumps(_device_dict(d))))


def test_interphase_vectors_decode_to_rods_between_neighbours_on_places_of_every_phase(
        circuit):
    # vertical A, B, C: a rod joins A-B or B-C, never A-C (it would pass through B); each
    # at a place that is a node of every phase, its mass and stiffness within the bounds;
    # the circuit model takes every design (each rod finds its two nodes)
    assert adjacent_pairs(circuit) == (("A", "B"), ("B", "C"))
    tri = dataclasses.replace(circuit, phases=(Phase("A", y=-4.0), Phase("B", y=4.0),
                                               Phase("C", z=7.0)))
    assert adjacent_pairs(tri) == (("A", "B"), ("A", "C"), ("B", "C"))
    p = DesignProblem(circuit, device="interphase", count=3, mass_bounds=(5.0, 30.0),
                      stiffness_bounds=(1e7, 5e7), speeds=SPEEDS)
    assert p.size == 4 and p.free[:4] == ("design1.place", "design1.pair", "design1.mass",
                                          "design1.axial_stiffness")
    nodes = {ph: {(s, round(x, 6)) for q, s, x in clamp_places(circuit) if q == ph}
             for ph in "ABC"}
    seen = set()
    for x in _vectors(p):
        devices = p.devices(x)
        for d in devices:
            assert d.type == "interphase" and d.phases in (("A", "B"), ("B", "C"))
            assert all((d.span, round(d.position, 6)) in nodes[ph] for ph in d.phases)
            # merged rods sum their masses and stiffnesses: up to three in one
            assert 5.0 - 1e-12 <= d.mass <= 3 * 30.0 + 1e-12
            assert 1e7 - 1e-3 <= d.axial_stiffness <= 3 * 5e7 + 1e-3
            assert _round_trip(d) == d
            seen.add(d.phases)
        assert len({(d.phases, d.position) for d in devices}) == len(devices)
    assert seen == {("A", "B"), ("B", "C")}
    model = as_model(dataclasses.replace(circuit, devices=p.devices(_vectors(p)[5])))
    assert model.mesh.strings.a.size > as_model(circuit).mesh.strings.a.size
    # two rods on one place between one pair: one rod, bars side by side
    x = np.array([4, 1, 10.0, 2e7] * 2 + [7, 0, 20.0, 3e7])
    rods = p.devices(x)
    assert len(rods) == 2 and rods[0].mass == 20.0 and rods[0].axial_stiffness == 4e7
    # default: the stiffness fixed (3.2e7 N), not searched; two phases: the pair neither
    two = DesignProblem(dataclasses.replace(circuit, phases=circuit.phases[:2]),
                        device="interphase", speeds=SPEEDS)
    assert two.free == ("design1.place", "design1.mass")
    assert two.devices([3, 12.0])[0].axial_stiffness == 3.2e7


def _covered(spoilers, points):
    return {y for y in points if any(d.position <= y <= d.end for d in spoilers)}


def test_spoiler_vectors_decode_to_stretches_on_the_grid_merged_where_they_overlap(coarse):
    # every spoiler starts and ends on the span's twentieths, runs the asked fraction of
    # the span to half a twentieth (at least one, at most to the right support), and a
    # design's spoilers cover exactly the grid points the unmerged ones do, apart
    L = coarse.span.length
    g = grid(coarse.span)
    assert len(g) == 21 and g[0] == 0.0 and g[-1] == L
    p = DesignProblem(coarse, device="spoiler", count=3, coefficients="denhartog-synthetic",
                      length_bounds=(0.05, 0.6), speeds=SPEEDS)
    assert p.free == tuple(f"design{k}.{v}" for k in (1, 2, 3) for v in ("place", "length"))
    for x in _vectors(p, n=60):
        one = [p.space.device(v, "d") for v in p.values(x)]
        for d, v in zip(one, p.values(x), strict=True):
            assert d.position in g and d.end in g and d.position < d.end <= L
            want = min(max(v["length"] * L, L / 20), L - d.position)
            assert abs((d.end - d.position) - want) <= L / 40 + 1e-9
        merged = sorted(p.devices(x), key=lambda d: d.position)
        for a, b in itertools.pairwise(merged):
            assert a.end < b.position
        assert _covered(merged, g) == _covered(one, g)
        for d in merged:
            assert d.coefficients == "denhartog-synthetic" and d.mass == 0.0
            assert _round_trip(d) == d


def test_a_spoiler_with_the_ice_s_own_table_scores_the_line_without_devices_exactly(
        coarse, tmp_path):
    # every design, wherever its spoilers: the same aerodynamics, bit for bit, so the same
    # onset and the same time-domain amplitude as the line without them, and no
    # improvement claimed
    p = DesignProblem(coarse, device="spoiler", count=2, coefficients=coarse.ice.coefficients,
                      speeds=SPEEDS, duration=5.0)
    res = design(p, tmp_path, workers=1, generations=0, population=2, verify=1)
    assert len(res.evaluations) == 1 + 2 * 4
    for e in res.evaluations:
        assert e["value"] == res.before["value"]
        assert e["onset_mode"] == res.before["onset_mode"]
    assert not res.improves
    without, best = res.verification
    assert best["devices"] and best["vertical_ptp_m"] == without["vertical_ptp_m"]
    # the result carries the spoilers' parameters: the table, the vector's entries
    d = res.to_dict()
    assert d["space"]["coefficients"] == "triangular" and d["design"][0]["end"] > 0.0
    ds = res.to_xarray()
    assert list(ds["variable"].values) == list(p.free)
    assert np.isnan(ds["vector"].values[0]).all()
    np.testing.assert_array_equal(ds["vector"].values[1:],
                                  [e["vector"] for e in res.evaluations[1:]])


def test_a_rod_between_identical_phases_at_midspan_hangs_each_as_half_its_mass(coarse):
    # two identical phases move alike under the rod's weight and in a uniform wind, so the
    # rod stays unstressed and each phase carries half its weight at midspan: each phase's
    # positions are those of the phase alone with an added mass of half the rod's there
    # (1e-12 of the span: the same loads, two Newton solves to round-off through another
    # factorisation, some 3e-14 m apart; a gram more of added mass moves them 3e-6 m); a
    # massless rod leaves the no-wind state as it was, exactly
    line = dataclasses.replace(coarse, phases=(Phase("A"), Phase("B", z=-8.0)))
    p = DesignProblem(line, device="interphase", mass_bounds=(16.0, 16.0), speeds=SPEEDS)
    mid = [i for i, (_, _, x) in enumerate(p.places) if x == 200.0]
    rod, = p.devices(mid)
    assert rod.phases == ("A", "B") and rod.mass == 16.0 and rod.position == 200.0
    tied = dataclasses.replace(line, devices=(rod,))
    half = dataclasses.replace(coarse, devices=(Device(type="mass", position=200.0,
                                                       mass=8.0),))
    mt, mh = as_model(tied), as_model(half)
    st, sh = static_wind(tied, [0.0, 12.0]), static_wind(half, [0.0, 12.0])
    for k in range(2):
        ref = mh.mesh.X + sh.states[k][:, :3]
        for ph in range(2):
            nodes = mt.phase_nodes[ph]
            pos = mt.mesh.X[nodes] + mt.phase_states(st.states, ph)[k][:, :3]
            np.testing.assert_allclose(pos - [0.0, 0.0, -8.0 * ph], ref, atol=1e-12 * 400.0)
    bare = as_model(coarse).mesh.X + static_wind(coarse, [0.0]).states[0][:, :3]
    assert np.abs(mh.mesh.X + sh.states[0][:, :3] - bare).max() > 0.01  # 8 kg do sag it
    light = DesignProblem(line, device="interphase", mass_bounds=(0.0, 0.0), speeds=SPEEDS)
    massless = dataclasses.replace(line, devices=light.devices(mid))
    m0, m1 = as_model(massless), as_model(line)
    s0, s1 = static_wind(massless, [0.0]), static_wind(line, [0.0])
    for ph in range(2):  # the rod's nodes interleave the phases: compare phase by phase
        np.testing.assert_array_equal(m0.mesh.X[m0.phase_nodes[ph]],
                                      m1.mesh.X[m1.phase_nodes[ph]])
        np.testing.assert_array_equal(m0.phase_states(s0.states, ph),
                                      m1.phase_states(s1.states, ph))


def test_a_resumed_search_computes_no_design_twice(tmp_path):
    # a span of four 100 m elements: spoilers of a fifth to 0.3 of it run one element (a
    # quarter, the nearest) from 0, 100, 200 or 300 m, 4 designs; 6 candidates must
    # repeat some, each computed once, and the search run again computes nothing (its
    # verification neither); the same for rods
    line = _coarse(load_case("benchmark"), element=100.0)
    p = DesignProblem(line, device="spoiler", count=1, coefficients="denhartog-synthetic",
                      length_bounds=(0.2, 0.3), speeds=SPEEDS, duration=1.0)
    first = design(p, tmp_path / "s", workers=1, generations=0, population=3, verify=1)
    c = first.diagnostics.counters
    assert c["evaluations"] - 1 > 4 >= c["designs"]
    # the line without, every design, and the verification of it and of the best
    assert c["computed"] == 1 + c["designs"] + 2
    again = design(p, tmp_path / "s", workers=1, generations=0, population=3, verify=1)
    assert again.diagnostics.counters["computed"] == 0
    assert again.to_dict()["design"] == first.to_dict()["design"]
    assert again.verification == first.verification
    circuit = dataclasses.replace(line, phases=(Phase("A"), Phase("B", z=-8.0)))
    q = DesignProblem(circuit, device="interphase", speeds=SPEEDS, duration=1.0)
    one = design(q, tmp_path / "i", workers=1, generations=0, population=2, verify=0)
    two = design(q, tmp_path / "i", workers=1, generations=0, population=2, verify=0)
    assert one.diagnostics.counters["computed"] >= 2
    assert two.diagnostics.counters["computed"] == 0
    assert two.after == one.after and two.to_dict()["design"] == one.to_dict()["design"]


def test_the_command_names_the_option_it_refuses(coarse, tmp_path):
    case = tmp_path / "coarse.toml"
    case.write_text(case_to_toml(coarse))
    base = ["design", str(case), "--speeds", "10:20:2", "--generations", "0", "--population",
            "2", "--verify", "0", "--workers", "1", "--quiet"]
    for extra, option in [(["--device", "interphase"], "--device"),
                          (["--device", "spoiler"], "--coefficients"),
                          (["--device", "spoiler", "--coefficients", "nosuchtable"],
                           "--coefficients"),
                          (["--device", "pendulum", "--coefficients", "triangular"],
                           "--coefficients"),
                          (["--device", "spoiler", "--coefficients", "triangular",
                            "--length", "0.5:2"], "--length")]:
        r = CliRunner().invoke(main, base + extra + ["--out", str(tmp_path / "d")])
        assert r.exit_code == 2, r.output
        lines = [t for t in r.output.splitlines() if t.strip()]
        assert len(lines) == 1 and option in lines[0], r.output
    assert "[[phase]]" in CliRunner().invoke(main, [*base, "--device", "interphase"]).output
    for kwargs, key in [({"coefficients": "triangular", "mass_bounds": (1.0, 2.0)}, "--mass"),
                        ({"coefficients": 3.0}, "--coefficients"),
                        ({"coefficients": "triangular", "arm_bounds": (0.2, 0.3)}, "--arm")]:
        with pytest.raises(CaseError) as err:
            DesignProblem(coarse, device="spoiler", **kwargs)
        assert err.value.key == key
