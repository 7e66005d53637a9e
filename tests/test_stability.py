"""Aeroelastic stability: Den Hartog, zero wind, solvers, tracking."""

import math

import numpy as np
import pytest

from icegallop.analysis.modal import modal_analysis
from icegallop.analysis.stability import stability

from .lines import make_line, write_table


def test_den_hartog_onset_of_a_single_conductor(tmp_path):
    # CM ≡ 0, tiny drag, CL = −a sin α: the lowest vertical mode loses its damping when
    # ½ρUD|CL' + CD| = 2mζω, i.e. U = 4mζω / (ρD|CL' + CD|)
    a, cd = 1.2, 0.02
    p = write_table(tmp_path / "dh.csv", lambda x: cd + 0.0 * x, lambda x: -a * np.sin(x),
                    lambda x: 0.0 * x)
    line = make_line(ice={"angle": 0.0, "coefficients": p},
                     damping={"frequencies": [0.2, 1.0], "ratios": [0.02, 0.02]})
    modes = modal_analysis(line, count=6)
    k = next(i for i, lab in enumerate(modes.labels) if lab.direction == "vertical")
    w, zeta = 2 * math.pi * modes.frequency_hz[k], modes.damping_ratio[k]
    m, D = line.mass_per_length, line.conductor.diameter
    expect = 4 * m * zeta * w / (1.275 * D * abs(-a + cd))
    res = stability(line, np.linspace(0.0, 2.0 * expect, 9), count=6)
    assert res.onset_mode == modes.labels[k].text
    # "within a few %": the in-plane mode also moves the conductor along the span (1 % of
    # its kinetic energy), where the wind does no work, and the onset is interpolated
    assert res.onset_speed == pytest.approx(expect, rel=0.03)


def test_zero_wind_gives_back_the_structural_modes(benchmark_line):
    res = stability(benchmark_line.with_speeds([0.0]), count=12)
    modes = modal_analysis(benchmark_line, count=12)
    assert [m.label for m in res.modes] == [lab.text for lab in modes.labels]
    f = res.frequency_hz[:, 0]
    z = res.damping_ratio[:, 0]
    # damped frequency ω√(1−ζ²) differs from ω by ζ²/2 ≈ 1e-5
    np.testing.assert_allclose(f, modes.frequency_hz, rtol=2e-5)
    np.testing.assert_allclose(z, modes.damping_ratio, rtol=1e-6)


def test_full_and_modal_solvers_agree():
    line = make_line(subconductors=4, separation=0.4, element_length=10.0,
                     ice={"angle": 5.0, "coefficients": "denhartog-synthetic"})
    speeds = [0.0, 4.0, 8.0]
    a = stability(line, speeds, count=8, method="full")
    b = stability(line, speeds, count=8, method="modal")
    # a Ritz basis of 24 structural modes is accurate to ~1e-5 for the 8 lowest
    np.testing.assert_allclose(a.frequency_hz, b.frequency_hz, rtol=1e-4)
    np.testing.assert_allclose(a.damping_ratio, b.damping_ratio, atol=1e-5)
    assert [m.label for m in a.modes] == [m.label for m in b.modes]


def test_modes_are_tracked_through_crossings():
    # with the synthetic table the 2-loop vertical and 2-loop horizontal modes are nearly
    # degenerate: tracking by shape must keep them apart (vertical loses damping,
    # horizontal gains it from drag)
    line = make_line(subconductors=4, separation=0.4, element_length=10.0,
                     ice={"coefficients": "denhartog-synthetic"})
    res = stability(line, np.linspace(0.0, 6.0, 7), count=6)
    by = {m.label: m for m in res.modes}
    assert np.all(np.diff(by["2-loop vertical"].damping_ratio) < 0)
    assert np.all(np.diff(by["2-loop horizontal"].damping_ratio) > 0)
    assert res.onset_speed is not None
    assert res.to_dict()["onset_speed_m_s"] == res.onset_speed


def test_labels_do_not_depend_on_where_a_sweep_starts(benchmark_line):
    # at 20 m/s the benchmark's modes are strongly coupled; asked for 20 m/s alone, the
    # analysis must still reach them from the no-wind modes and label them as the sweep from
    # 0 m/s does, with the same eigenvalues (static states from different continuations
    # agree to the Newton tolerance, ~1e-9 relative in λ)
    full = stability(benchmark_line, np.arange(0.0, 21.0, 1.0), method="modal")
    alone = stability(benchmark_line, [20.0], method="modal")
    assert alone.speeds.tolist() == [20.0]
    lam_full = {m.label: m.eigenvalues[-1] for m in full.modes}
    lam_alone = {m.label: m.eigenvalues[-1] for m in alone.modes}
    assert lam_alone.keys() == lam_full.keys()
    for label, lam in lam_alone.items():
        assert lam == pytest.approx(lam_full[label], rel=1e-6), label


@pytest.mark.parametrize("wind", [12.0, 20.0])
def test_growth_rates_at_one_speed_are_the_tracked_modes_own(benchmark_line, wind):
    # the untracked eigenproblem at one speed (what a run's settling estimate uses) is the
    # tracked analysis's at that speed: the same modes below the cut-off, the same
    # eigenvalues (one linear system, one solver; 1e-10 of the rates is round-off)
    from icegallop.analysis.stability import growth_rates

    rates = np.sort(growth_rates(benchmark_line, wind))
    tracked = np.sort([m.eigenvalues[0].real for m in stability(benchmark_line, [wind],
                                                                  refine=False).modes])
    np.testing.assert_allclose(rates, tracked, rtol=0, atol=1e-10)
