"""The search for anti-galloping devices: its bounds, its journal, its consistency.

On a coarse benchmark span (20 m elements: the stability analysis in a fraction of a
second) so that a search of a few generations stays small.
"""

import dataclasses
import json

import pytest
from click.testing import CliRunner

from icegallop.cli import main
from icegallop.errors import CaseError
from icegallop.io.case import case_to_toml, load_case
from icegallop.study.design import DesignProblem, design, score

SPEEDS = (10.0, 12.0, 14.0, 16.0, 18.0, 20.0)


@pytest.fixture(scope="module")
def coarse():
    line = load_case("benchmark")
    return dataclasses.replace(line, span=dataclasses.replace(line.span, element_length=20.0))


def test_search_reports_what_its_designs_score_and_resumes_from_its_journal(coarse, tmp_path):
    # the best design is the best of the journal; re-scoring it after the others gives
    # the same onset, exactly (the same deterministic analysis: every ARPACK start vector
    # seeded, none depends on what was computed before); a second search in the same
    # directory computes nothing again (its time-domain verification neither) and finds
    # the same design
    problem = DesignProblem(coarse, count=1, speeds=SPEEDS, duration=10.0)
    first = design(problem, tmp_path, workers=1, generations=1, population=2, verify=1)
    values = [e["value"] for e in first.evaluations if e["devices"]]
    assert first.after["value"] == max(values)
    again = score(problem.spec(), [dict(d) for d in first.to_dict()["design"]])
    assert again["value"] == first.after["value"]
    assert first.to_dict()["design"][0]["position"] in {p for _, _, p in problem.places}
    second = design(problem, tmp_path, workers=1, generations=1, population=2, verify=1)
    assert second.diagnostics.counters["resumed"] == first.diagnostics.counters["evaluations"]
    assert second.diagnostics.counters["evaluations"] == \
        first.diagnostics.counters["evaluations"]
    assert second.diagnostics.counters["computed"] == 0
    assert second.to_dict()["design"] == first.to_dict()["design"]
    # the verification: the line without devices and the best design in the time domain
    assert first.verification[0]["devices"] == []
    assert len(first.verification) == 2
    # and it says whether that run settled, as the run itself does
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    run = simulate(coarse, SPEEDS[-1], SimulationSettings(duration=10.0, dt=0.01))
    assert first.verification[0]["settled"] is bool(run.settled)
    assert first.verification[0]["vertical_ptp_m"] == pytest.approx(
        run.span_max["vertical_ptp_m"], rel=1e-12)
    # the same face as every result: its dataset holds every evaluation's objective
    ds = first.to_xarray()
    assert list(ds["objective"].values) == [e["value"] for e in first.evaluations]
    assert ds.attrs["after"] == first.after["value"]
    assert len(first.plot().axes[0].lines) == 3


def test_devices_too_light_to_matter_change_nothing(coarse, tmp_path):
    # pendulums of at most a microgram: every design scores the line's own onset (to the
    # refinement's 1e-9), so the search cannot claim an improvement
    problem = DesignProblem(coarse, count=1, speeds=SPEEDS, mass_bounds=(0.0, 1e-9),
                            duration=10.0)
    res = design(problem, tmp_path, workers=1, generations=0, population=2, verify=0)
    for e in res.evaluations:
        assert e["value"] == pytest.approx(res.before["value"], rel=1e-9)


def test_a_search_elsewhere_is_refused_and_bad_options_name_themselves(coarse, tmp_path):
    p = DesignProblem(coarse, count=1, speeds=SPEEDS, duration=10.0)
    design(p, tmp_path, workers=1, generations=0, population=2, verify=0)
    other = DesignProblem(coarse, count=2, speeds=SPEEDS, duration=10.0)
    with pytest.raises(CaseError, match="another design search"):
        design(other, tmp_path, workers=1, generations=0, population=2, verify=0)
    for kwargs, key in [({"device": "rocket"}, "--device"), ({"count": 0}, "--count"),
                        ({"objective": "beauty"}, "--objective"),
                        ({"speeds": (10.0,)}, "--speeds"),
                        ({"mass_bounds": (5.0, 1.0)}, "--mass")]:
        with pytest.raises(CaseError) as err:
            DesignProblem(coarse, **kwargs)
        assert err.value.key == key


def test_design_command_prints_one_json_object(coarse, tmp_path):
    case = tmp_path / "coarse.toml"
    case.write_text(case_to_toml(coarse))
    r = CliRunner().invoke(main, [
        "design", str(case), "--count", "1", "--speeds", "10:20:2", "--generations", "0",
        "--population", "2", "--verify", "0", "--duration", "10", "--workers", "1",
        "--out", str(tmp_path / "d"), "--json", "--quiet"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["objective"] == "onset" and d["before"]["value"] > 0.0
    assert d["after"]["value"] == max(e["value"] for e in d["evaluations"] if e["devices"])
    assert (tmp_path / "d" / "design.json").exists()


def test_clearance_objective_of_two_phases_below_the_onset_is_their_spacing(coarse):
    # two identical phases 8 m apart below the onset (12 m/s; 13.99 on this span) hang and
    # swing alike, so the closest points of their centre lines are on the steepest
    # element, 8 sqrt(1 - d_z^2) apart (d its direction in the static state: two parallel
    # polylines offset by 8 m vertically), less both bundles' outer radii; each run's 2 cm
    # initial perturbation decays under the aerodynamic damping (ratio ~5 %) to below a
    # millimetre in 30 s, hence 5 mm. Galloping at 18 m/s brings them closer than that.
    import numpy as np

    from icegallop.analysis.static import solve_wind_state
    from icegallop.model.line import Phase
    from icegallop.models import as_model

    circuit = dataclasses.replace(coarse, phases=(Phase("A"), Phase("B", z=-8.0)))
    model = as_model(coarse)
    u, _ = solve_wind_state(model, 12.0)
    P = model.section_X + model.sections(u)[:, :3]
    d = np.diff(P, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    b = coarse.bundle
    outer = b.separation / 2 ** 0.5 + coarse.conductor.diameter / 2
    rest = 8.0 * float(np.sqrt(1.0 - d[:, 2] ** 2).min()) - 2 * outer
    calm = DesignProblem(circuit, objective="clearance", speeds=(10.0, 12.0), duration=30.0)
    assert score(calm.spec(), [])["value"] == pytest.approx(rest, abs=0.005)
    windy = DesignProblem(circuit, objective="clearance", speeds=(12.0, 18.0), duration=60.0)
    assert score(windy.spec(), [])["value"] < rest - 0.05
    with pytest.raises(CaseError, match="needs a circuit"):
        DesignProblem(coarse, objective="clearance")
