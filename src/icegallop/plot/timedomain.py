"""Time-domain figures: histories at the stations, midspan orbit, envelope along the span."""

from __future__ import annotations

from icegallop.conventions import rotation_deg_from_theta_x
from icegallop.plot.style import COLORS, figure


def plot_simulation(result):
    """Time histories, midspan orbit and envelope of a :class:`SimulationResult`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure(2, 3, figsize=(14, 7))
    t = result.time
    labels = {"vertical": "vertical [m]", "horizontal": "horizontal [m]",
              "rotation": "rotation [deg]"}
    styles = ["-", "--", ":", "-."]
    bundles = result.model.bundles
    # one bundle: its stations; several (a circuit's phases): every phase's midspan
    shown = list(result.histories.items())[:len(styles)] if len(bundles) == 1 else [
        (name, result.histories[f"{prefix}mid"]) for name, _, _, prefix in bundles
        if f"{prefix}mid" in result.histories]
    for ax, comp in zip(axes[0], ("vertical", "horizontal", "rotation"), strict=True):
        for k, (name, h) in enumerate(shown):
            ax.plot(t, h[comp], styles[k % len(styles)],
                    color=COLORS["torsional" if comp == "rotation" else comp], lw=0.7,
                    label=name if len(bundles) == 1 else f"{name} midspan")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(labels[comp])
        ax.legend(fontsize=7, loc="upper left")
    mask = result.tail_mask()
    axes[0, 0].axvspan(t[mask][0], t[-1], color="0.9", zorder=0)
    axes[0, 0].set_title(f"{result.case} at {result.wind:g} m/s (shaded: settled tail)",
                         fontsize=9)
    mids = [(name, result.histories[f"{prefix}mid"]) for name, _, _, prefix in bundles
            if f"{prefix}mid" in result.histories]
    mids = mids or [("", next(iter(result.histories.values())))]
    for k, (name, mid) in enumerate(mids):
        ls = styles[k % len(styles)]
        label = name if len(mids) > 1 else None
        axes[1, 0].plot(mid["horizontal"][mask], mid["vertical"][mask], ls, color="k",
                        lw=0.6, label=label)
        axes[1, 1].plot(mid["vertical"][mask], mid["rotation"][mask], ls,
                        color=COLORS["torsional"], lw=0.6, label=label)
    ax = axes[1, 0]
    ax.set_xlabel("horizontal [m]")
    ax.set_ylabel("vertical [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("midspan orbit over the tail", fontsize=9)
    ax = axes[1, 1]
    ax.set_xlabel("vertical [m]")
    ax.set_ylabel("rotation [deg]")
    ax.set_title("vertical–torsional coupling at midspan", fontsize=9)
    if len(mids) > 1:
        axes[1, 0].legend(fontsize=7, loc="upper left")
    ax = axes[1, 2]
    snap_mask = result.snapshot_time >= t[mask][0] - 1e-9
    x = result.model.x
    if snap_mask.sum() >= 2 and x.size > 1:
        snaps = result.model.sections(result.snapshots[snap_mask])
        rot = rotation_deg_from_theta_x(snaps[:, :, 3])
        axr = ax.twinx()
        start = 0
        for k, (name, _, own, _) in enumerate(bundles):  # the sections, bundle by bundle
            part = slice(start, start + own.x.size)
            start += own.x.size
            ls = styles[k % len(styles)]
            tag = f" ({name})" if len(bundles) > 1 else ""
            for comp, d in (("vertical", 2), ("horizontal", 1)):
                ptp = snaps[:, part, d].max(axis=0) - snaps[:, part, d].min(axis=0)
                ax.plot(x[part], ptp, ls, color=COLORS[comp], label=f"{comp} ptp [m]{tag}")
            axr.plot(x[part], rot[:, part].max(axis=0) - rot[:, part].min(axis=0), ls,
                     color=COLORS["torsional"], label=f"rotation ptp [deg]{tag}")
        axr.set_ylabel("rotation ptp [deg]", color=COLORS["torsional"])
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("position along span [m]")
    ax.set_ylabel("peak-to-peak [m]")
    ax.set_title("envelope along the span (snapshots of the tail)", fontsize=9)
    return fig
