"""Reconstruct the aerodynamic coefficients of the benchmark's triangular ice.

The benchmark paper (Zanelli et al.) shows the coefficients of its triangular ice (from
Matsumiya et al. 2018) only as a figure (Fig. 5b); no numeric table is public. This script
builds the table that icegallop ships as ``triangular``: a chord-symmetric profile
(:class:`icegallop.aero.profiles.SymmetricProfile`) fitted so that icegallop's *own* static
and stability analyses of ``benchmark`` (ice at −10°) and ``benchmark-plus10`` (+10°)
reproduce what the paper states (§4.2.1, §4.2.2, §4.3.1, §4.3.2):

    −10°, 20 m/s, midspan: rotation ≈ −14°, vertical ≈ 0, horizontal 4–5 m; onset ≈ 14 m/s
    +10°, 20 m/s, midspan: rotation 15–17°, vertical 3–4 m, horizontal ≈ 9 m; onset ≈ 12 m/s
    frequencies rise with wind at −10° (tension up) and fall at +10° (tension down)

The galloping amplitudes (Tables 5, 6) are deliberately *not* fitted: they stay an
independent check of the dynamic methods.

Usage::

    python tools/reconstruct_triangular_ice.py               # fit and write the table
    python tools/reconstruct_triangular_ice.py --check       # evaluate the shipped table
    python tools/reconstruct_triangular_ice.py --regenerate  # rewrite it from its header

Five parameters are fitted to the ten statements, so the least-squares problem is
overdetermined and its optimum well defined: the amplitude and angle of the lift peak and
of the moment peak, and the drag with the apex into the wind. The others are fixed by the
shape, where the benchmark's angles of attack (±30° at most) say little: no ``sin 2α``
terms, the drag from behind 0.2 above the drag from the front, the broadside drag
``C_D(90°) = 2.0`` of a sharp-edged section 1.5 D deep, a moment peak about 18° wide, and a
lift peak about 9° wide — the sharpest allowed, since the statements keep rewarding a
sharper stall (free, the fit drifts towards ever narrower and taller peaks). The fit runs on
10 m elements (four times cheaper) from a fixed starting point, to tight tolerances; the
final figures are evaluated on the benchmark's 5 m mesh, and the parameters are rounded to
four significant digits, which is what makes a re-run land on the same table.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from icegallop.aero.profiles import PARAMETERS, SymmetricProfile
from icegallop.aero.table import load_table
from icegallop.analysis.stability import stability
from icegallop.analysis.static import static_wind
from icegallop.io.case import load_case

TABLE = Path(__file__).parents[1] / "src" / "icegallop" / "data" / "tables" / "triangular.csv"

#: (case, quantity, target, tolerance): the residual is (value − target) / tolerance
TARGETS = [
    ("benchmark", "rotation_deg", -14.0, 0.5),
    ("benchmark", "vertical_m", 0.0, 0.25),
    ("benchmark", "horizontal_m", 4.5, 0.25),
    ("benchmark", "onset_m_s", 14.0, 0.25),
    ("benchmark-plus10", "rotation_deg", 16.0, 0.5),
    ("benchmark-plus10", "vertical_m", 3.5, 0.25),
    ("benchmark-plus10", "horizontal_m", 9.0, 0.25),
    ("benchmark-plus10", "onset_m_s", 12.0, 0.25),
]

#: the fitted parameters, their starting point, bounds and the scale of a weak pull
#: towards the start (order of FREE)
FREE = ("d0", "l1", "mu_l", "m1", "mu_m")
START = np.array([1.15, 1.8, 13.8, 0.8, 19.0])
LOWER = [0.6, 0.0, 3.0, 0.0, 3.0]
UPPER = [1.6, 2.0, 40.0, 1.5, 45.0]
PRIOR_SCALE = np.array([0.5, 1.0, 20.0, 1.0, 20.0])
#: fixed by the shape (see the module docstring)
BACK_DRAG = 0.2       # C_D(180°) − C_D(0°)
BROADSIDE_DRAG = 2.0  # C_D(90°)
KAPPA_LIFT = 40.0     # the lift peak about 9° wide: the sharpest the fit may use (the
                      # statements keep rewarding a sharper stall)
KAPPA_MOMENT = 10.0   # the moment peak about 18° wide


def profile_of(x) -> SymmetricProfile:
    """The full profile from the fitted parameters ``x`` (order of :data:`FREE`)."""
    p = dict(zip(FREE, (float(v) for v in x), strict=True))
    d2 = BROADSIDE_DRAG - p["d0"] - 0.5 * BACK_DRAG
    return SymmetricProfile(d1=BACK_DRAG, d2=d2, l2=0.0, m2=0.0, kappa_l=KAPPA_LIFT,
                            kappa_m=KAPPA_MOMENT, **p)
SPEEDS = [0.0, 4.0, 8.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0, 17.0, 18.0, 19.0, 20.0]


def evaluate(profile: SymmetricProfile, element_length: float = 5.0,
             workdir: Path | None = None) -> dict:
    """Static state at 20 m/s, frequency trend and onset speed of both benchmark cases."""
    workdir = workdir or Path(tempfile.mkdtemp())
    path = workdir / f"profile-{abs(hash(profile.to_json()))}.csv"
    path.write_text(profile.table(name=str(path)).to_csv())
    out = {}
    for case in ("benchmark", "benchmark-plus10"):
        line = load_case(case)
        line = dataclasses.replace(
            line, span=dataclasses.replace(line.span, element_length=element_length),
            ice=dataclasses.replace(line.ice, coefficients=str(path)))
        st = static_wind(line, SPEEDS)
        stab = stability(line, static=st, count=16)
        mid = st.station("mid")
        zeta_min = stab.damping_ratio.min(axis=0)
        onset = stab.onset_speed
        if onset is None:  # keep the objective continuous when nothing is unstable yet
            onset = SPEEDS[-1] + 100.0 * float(zeta_min[-1])
        out[case] = {"rotation_deg": float(mid["rotation_deg"][-1]),
                     "vertical_m": float(mid["vertical_m"][-1]),
                     "horizontal_m": float(mid["horizontal_m"][-1]),
                     "onset_m_s": float(onset), "onset_mode": stab.onset_mode,
                     "frequency_ratio": float(np.mean(stab.frequency_hz[:, -1]
                                                      / stab.frequency_hz[:, 0]))}
    load_table.cache_clear()
    return out


def residuals(x: np.ndarray, workdir: Path, log) -> np.ndarray:
    prof = profile_of(x)
    res = evaluate(prof, element_length=10.0, workdir=workdir)
    r = [(res[c][q] - t) / tol for c, q, t, tol in TARGETS]
    # the frequency trends of §4.2.2 and §4.3.2 (one-sided)
    r.append(max(0.0, 1.0 - res["benchmark"]["frequency_ratio"]) * 100.0)
    r.append(max(0.0, res["benchmark-plus10"]["frequency_ratio"] - 1.0) * 100.0)
    r.extend(0.1 * (x - START) / PRIOR_SCALE)
    log(f"cost {0.5 * float(np.dot(r, r)):10.4f}  " + " ".join(f"{v:8.3f}" for v in x))
    return np.array(r)


def report(profile: SymmetricProfile) -> dict:
    """Print and return the achieved values (5 m mesh) beside the targets."""
    res = evaluate(profile)
    print(f"{'case':<18}{'quantity':<15}{'target':>9}{'achieved':>10}")
    for c, q, t, tol in TARGETS:
        print(f"{c:<18}{q:<15}{t:>9.2f}{res[c][q]:>10.2f}   (tolerance {tol:g})")
    for c in res:
        print(f"{c:<18}{'onset mode':<15}{'':>9}  {res[c]['onset_mode']}")
        print(f"{c:<18}{'f(20)/f(0)':<15}{'':>9}{res[c]['frequency_ratio']:>10.3f}")
    _cd, cl, cm = profile.coefficients(np.array([-10.0, 10.0]))
    print(f"at zero wind incidence: -10° profile CL = {cl[0]:+.3f}, CM = {cm[0]:+.3f}; "
          f"+10° profile CL = {cl[1]:+.3f}, CM = {cm[1]:+.3f}")
    return res


def write_table(profile: SymmetricProfile, res: dict, path: Path = TABLE) -> None:
    lines = [
        "Triangular ice of the CRIEPI/POLIMI benchmark (apex distance from the conductor",
        "surface = its radius): RECONSTRUCTED, not measured. Coefficients of one sub-conductor",
        "against the angle of attack of the ice chord (apex into the wind at 0 deg), CD and CL",
        "on the diameter, CM on its square, positive nose up. Fitted by",
        "tools/reconstruct_triangular_ice.py so that icegallop's static and stability analyses",
        "reproduce the paper's statements (sections 4.2.1-4.3.2); see docs/aerodynamics.md.",
        f"profile: {profile.to_json()}",
        "achieved (5 m elements): " + json.dumps(
            {c: {q: round(v, 3) for q, v in r.items() if isinstance(v, float)}
             for c, r in res.items()}),
    ]
    path.write_text(profile.table(name="triangular").to_csv(header="\n".join(lines)))
    print(f"wrote {path}")


def shipped_profile() -> SymmetricProfile:
    """The parameters recorded in the header of the shipped table."""
    for ln in TABLE.read_text().splitlines():
        if ln.startswith("# profile: "):
            return SymmetricProfile(**json.loads(ln[len("# profile: "):]))
    raise SystemExit(f"{TABLE} has no '# profile:' line")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="evaluate the shipped table only")
    ap.add_argument("--regenerate", action="store_true",
                    help="rewrite the table from the parameters in its header (no fit)")
    ap.add_argument("--max-evaluations", type=int, default=400)
    ap.add_argument("--table", type=Path, default=TABLE, help="where to write the table")
    ap.add_argument("--diff-step", type=float, default=1e-3,
                    help="relative finite-difference step of the Jacobian")
    args = ap.parse_args(argv)
    if args.check:
        report(shipped_profile())
        return
    if args.regenerate:
        prof = shipped_profile()
        write_table(prof, report(prof))
        return
    t0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        fit = least_squares(residuals, START, bounds=(LOWER, UPPER),
                            args=(Path(tmp), lambda s: print(s, file=sys.stderr, flush=True)),
                            diff_step=args.diff_step, x_scale=PRIOR_SCALE,
                            max_nfev=args.max_evaluations, xtol=1e-10, ftol=1e-12, gtol=1e-10)
    prof = profile_of([float(f"{v:.4g}") for v in fit.x])
    print(f"fit: {fit.message} ({fit.nfev} evaluations, {time.time() - t0:.0f} s)")
    print("fitted: " + ", ".join(f"{k}={v:.8g}" for k, v in zip(FREE, fit.x, strict=True)))
    print("parameters: " + ", ".join(f"{k}={v:.6g}" for k, v in zip(PARAMETERS, prof.vector(),
                                                                      strict=True)))
    write_table(prof, report(prof), args.table)


if __name__ == "__main__":
    main()
