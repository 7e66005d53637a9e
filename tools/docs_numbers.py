"""Write the numbers of the README and docs from the files that measured them.

    python tools/docs_numbers.py [--summary BENCHMARK_DIR/summary.json] [--speed SPEED.json]
    python tools/docs_numbers.py --check

The README and docs/model.md hold blocks between ``<!-- numbers:NAME -->`` and
``<!-- /numbers:NAME -->`` markers. Their content is generated here — never edited by
hand — from

* ``docs/benchmark-summary.json``: the ``summary.json`` of a full benchmark study
  (``icegallop benchmark``; ``--summary`` copies a new one in first), and
* ``docs/speed.json``: the figures the scripts in ``benchmarks/`` print, recorded with
  their ``--record docs/speed.json`` option (``--speed`` merges another record in).

``--check`` exits with status 1 if a block differs from what the files give (the test
suite runs it).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path

from icegallop.study.benchmark import one_amplitude, time_domain_cycle, window_spread

ROOT = Path(__file__).resolve().parents[1]
SUMMARY = ROOT / "docs" / "benchmark-summary.json"
SPEED = ROOT / "docs" / "speed.json"
FILES = (ROOT / "README.md", ROOT / "docs" / "model.md")
BLOCK = re.compile(r"(<!-- numbers:(?P<name>[\w-]+) -->\n)(?P<body>.*?)"
                   r"(<!-- /numbers:(?P=name) -->)", re.S)
CASES = {"benchmark": "−10°", "benchmark-plus10": "+10°"}


def _f(v, digits=2, unit=""):
    if v is None:
        return "–"
    return f"{v:.{digits}f}{unit}"


def _triplet(d: dict, digits=(2, 2, 0)) -> str:
    if not d:
        return "–"
    return (f"{d['vertical_ptp_m']:.{digits[0]}f} m / {d['horizontal_ptp_m']:.{digits[1]}f} m / "
            f"{d['rotation_ptp_deg']:.{digits[2]}f}°")


def block_benchmark(summary: dict, speed: dict) -> str:
    """The README's table of the benchmark beside the paper."""
    s = summary
    t4 = max(s["table4"], key=lambda r: abs(r["error_vs_criepi"]))
    rows = [
        "| | icegallop | paper |",
        "|---|---|---|",
        f"| sag without wind | {s['static_no_wind']['sag_m']:.3f} m | "
        f"{s['static_no_wind']['paper_sag_m']:.3f} m |",
        "| Table 4: 12 modes, order and labels | "
        f"{'all identical' if s['table4_order_and_labels_match'] else 'differ'} | — |",
        "| Table 4: largest frequency difference to CRIEPI | "
        f"{100 * abs(t4['error_vs_criepi']):.2f} % ({t4['label']}) | — |",
    ]
    for case, sign in CASES.items():
        c = s["cases"][case]
        st = c["static_20"]
        p = st["paper"]

        def rng(k, p=p):
            lo, hi = p[k]
            return f"≈ {lo:g}" if lo == hi else f"{lo:g} to {hi:g}"

        rows.append(f"| {sign}, 20 m/s, midspan static: rotation / vertical / horizontal | "
                    f"{st['rotation_deg']:+.1f}° / {st['vertical_m']:.2f} m / "
                    f"{st['horizontal_m']:.2f} m | {rng('rotation_deg')}° / "
                    f"{rng('vertical_m')} m / {rng('horizontal_m')} m |")
    o = {case: s["cases"][case]["onset_m_s"] for case in CASES}
    rows.append(f"| onset, −10° / +10° (stability analysis) | {_f(o['benchmark']['stability'])}"
                f" / {_f(o['benchmark-plus10']['stability'])} m/s | "
                f"{o['benchmark']['paper']:g} / {o['benchmark-plus10']['paper']:g} m/s |")
    for case, sign in CASES.items():
        c = s["cases"][case]
        a = c["amplitudes_20"]
        td = a["time_domain"]
        if one_amplitude(td):
            rows.append(f"| {sign}, 20 m/s, midspan peak-to-peak v / h / rot, time domain "
                        f"(settled) | {_triplet(td)} | CRIEPI {_triplet(a['paper']['CRIEPI'])} |")
        else:
            # a motion that does not settle (or whose windows of ~10 periods differ by more
            # than the 5 % of the settled test) has no one amplitude: its range over windows
            # of the tail, never one realisation (another machine's run gives another number)
            w = td["windows"]
            spread = " / ".join(f"{w[k]['min']:.{d}f}–{w[k]['max']:.{d}f}{u}"
                                for k, d, u in (("vertical_ptp_m", 1, " m"),
                                                ("horizontal_ptp_m", 1, " m"),
                                                ("rotation_ptp_deg", 0, "°")))
            why = ("not settled" if not td.get("settled") else
                   f"the tail's halves agree, but its windows differ by up to "
                   f"{100 * window_spread(td):.0f} %")
            rows.append(f"| {sign}, 20 m/s, midspan peak-to-peak v / h / rot, time domain "
                        f"({why}: the range over windows of ~10 periods of the tail) | "
                        f"{spread} | CRIEPI {_triplet(a['paper']['CRIEPI'])} |")
        orbits = c["orbits_20"]
        stable = [x for x in orbits["orbits"] if x["stable"]]
        if stable:
            text = "; ".join(f"{_triplet(x)} at {x['frequency_hz']:.3f} Hz" for x in stable)
            rows.append(f"| same, stable periodic orbits of the full model | {text} | — |")
        else:
            rows.append(f"| same, stable periodic orbits of the full model | none "
                        f"({len(orbits['orbits'])} unstable found) | — |")
        near = time_domain_cycle(a["energy_cycles"], td["frequency_hz"]) if td else None
        if near:
            rows.append(f"| same, energy-method cycle nearest the time-domain frequency "
                        f"({near['mode']}, {near['frequency_hz']:.3f} Hz; "
                        f"{near.get('verdict') or 'not assessed'}) | "
                        f"{_triplet(near['stations']['mid'])} | "
                        f"POLIMI {_triplet(a['paper']['POLIMI'])} |")
        exist = sum(c.get("verdict") == "can exist" for c in a["energy_cycles"])
        rows.append(f"| same, energy-method cycles the full model lets exist | {exist} of "
                    f"{len(a['energy_cycles'])} | — |")
    return "\n".join(rows) + "\n"


def block_speed(summary: dict, speed: dict) -> str:
    """The README's speed table, from ``benchmarks/speed.py --record``."""
    if not speed:
        return "(run `python benchmarks/speed.py --record docs/speed.json`)\n"
    td1, td10 = speed["time_domain_dt_0.001"], speed["time_domain_dt_0.01"]
    o = speed["orbit_20"]
    rows = [
        "| | |",
        "|---|---|",
        f"| time domain, benchmark at 20 m/s, Δt = 1 ms (Table 1) | real-time factor "
        f"{td1['real_time_factor']:.0f} ({td1['us_per_step']:.0f} µs per step, "
        f"{td1['newton_iterations_per_step']:.2f} Newton iterations per step) |",
        f"| same, Δt = 10 ms | real-time factor {td10['real_time_factor']:.0f} |",
        f"| static + stability, 21 wind speeds | {speed['static_21_speeds_s']:.1f} s + "
        f"{speed['stability_21_speeds_s']:.1f} s (with the library's "
        f"{speed['default_blas_threads']} BLAS threads: "
        f"{speed['stability_21_speeds_default_blas_s']:.1f} s) |",
        f"| energy method, 21 speeds, {speed['energy_cycles']} cycles with their Floquet "
        f"verdicts | {speed['energy_21_speeds_s']:.0f} s |",
        f"| one periodic orbit at 20 m/s with all its Floquet multipliers | "
        f"{speed['orbit_20_s']:.0f} s ({o['frequency_hz']:.3f} Hz, "
        f"{'stable' if o['stable'] else 'unstable'}) |",
        "| turbulent field at the 81 nodes over 800 s | "
        f"{speed['field_synthesis_800_s_s']:.2f} s |",
        f"| a turbulent run over a smooth one (Δt = 1 ms) | "
        f"{speed['turbulent_over_smooth_dt_0.001']:.2f}× |",
    ]
    if "turbulent_over_smooth_dt_0.01" in speed:
        rows.append(f"| same, Δt = 10 ms | {speed['turbulent_over_smooth_dt_0.01']:.2f}× |")
    if "modes_json_s" in speed:  # fresh processes, wall time
        rows += [f"| start-up: `icegallop modes benchmark --json` | "
                 f"{speed['modes_json_s']:.2f} s wall |",
                 f"| start-up: a 1 s `icegallop simulate benchmark --wind 20 --json` | "
                 f"{speed['simulate_1_s_s']:.2f} s wall |"]
    if "study_full_s" in speed:  # both cores
        rows += [f"| `icegallop benchmark` (two cores) | {speed['study_full_s'] / 60:.1f} min |",
                 f"| `icegallop benchmark --quick` (two cores) | "
                 f"{speed['study_quick_s']:.0f} s |"]
    return (f"One core unless said ({speed['blas']}; the machine's yardstick "
            f"{speed['machine_reference_ns']:.2f} ns per dependent multiply-add), from "
            "`python benchmarks/speed.py`:\n\n" + "\n".join(rows) + "\n")


def render(name: str, summary: dict, speed: dict) -> str:
    """The content of block ``name``."""
    renderers = {"benchmark": block_benchmark, "speed": block_speed}
    if name not in renderers:
        raise KeyError(f"no renderer for numbers block {name!r}")
    return renderers[name](summary, speed)


def update(text: str, summary: dict, speed: dict) -> str:
    """``text`` with every numbers block regenerated."""
    return BLOCK.sub(lambda m: m.group(1) + render(m.group("name"), summary, speed)
                     + m.group(4), text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--summary", help="summary.json of a full study to copy in first")
    ap.add_argument("--speed", help="a speed record to merge in first")
    ap.add_argument("--check", action="store_true", help="only check the blocks")
    args = ap.parse_args(argv)
    if args.summary:
        shutil.copy(args.summary, SUMMARY)
    speed = json.loads(SPEED.read_text()) if SPEED.exists() else {}
    if args.speed:
        speed.update(json.loads(Path(args.speed).read_text()))
        SPEED.write_text(json.dumps(speed, indent=1) + "\n")
    summary = json.loads(SUMMARY.read_text())
    stale = []
    for path in FILES:
        old = path.read_text()
        new = update(old, summary, speed)
        if new != old:
            stale.append(path.name)
            if not args.check:
                path.write_text(new)
    if args.check and stale:
        print("numbers out of date in " + ", ".join(stale) + ": run tools/docs_numbers.py")
        return 1
    print("numbers up to date" if not stale else "updated " + ", ".join(stale))
    return 0


if __name__ == "__main__":
    sys.exit(main())
