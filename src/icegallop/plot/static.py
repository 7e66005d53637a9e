"""Static configuration in wind (paper Figs. 9, 10, 14, 15)."""

from __future__ import annotations

import numpy as np

from icegallop.plot.style import COLORS, figure


def plot_static(result, reference: dict | None = None):
    """Displacements and rotation at 1/4 and 1/2 span vs wind, and the span's shape; with
    eccentric ice also the no-wind equilibrium it twists (:func:`plot_equilibrium`).

    Parameters
    ----------
    result : StaticWindResult
    reference : dict, optional
        Paper statements at midspan to overlay as bars: ``{"vertical_m": (speed, low,
        high), "horizontal_m": ..., "rotation_deg": ...}``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    model = result.model
    st = getattr(model, "structure", None)
    twisted = st is not None and getattr(st, "ice", None) is not None
    fig, axes = figure(1, 3 if twisted else 2, figsize=(15.5 if twisted else 11, 4.2))
    ax, ax_shape = axes[:2]
    if twisted:
        plot_equilibrium(axes[2], model)
    axr = ax.twinx()
    names = [s.name for s in model.stations]
    shown = [n for n in ("mid", "quarter") if n in names] or names[:4]
    for name, style in zip(shown, ("-", "--", ":", "-."), strict=False):
        s = result.station(name)
        tag = {"mid": "1/2", "quarter": "1/4"}.get(name, name)
        ax.plot(result.speeds, s["vertical_m"], style, color=COLORS["vertical"],
                label=f"vertical {tag}")
        ax.plot(result.speeds, s["horizontal_m"], style, color=COLORS["horizontal"],
                label=f"horizontal {tag}")
        axr.plot(result.speeds, s["rotation_deg"], style, color=COLORS["torsional"],
                 label=f"rotation {tag}")
    if reference:
        for comp, (sp, lo, hi) in reference.items():
            target = axr if comp == "rotation_deg" else ax
            key = {"rotation_deg": "torsional", "vertical_m": "vertical",
                   "horizontal_m": "horizontal"}[comp]
            target.errorbar([sp], [0.5 * (lo + hi)], yerr=[[0.5 * (hi - lo) + 1e-9]],
                            fmt="D", ms=7, mfc="white", capsize=4, color=COLORS[key],
                            label=f"paper, {key} 1/2")
    lo, hi = axr.get_ylim()
    axr.set_ylim(min(lo, -1.0), max(hi, 1.0))  # keep round-off from filling the axis
    ax.set_xlabel("wind speed [m/s]")
    ax.set_ylabel("displacement from no-wind state [m]")
    axr.set_ylabel("rotation [deg]", color=COLORS["torsional"])
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = axr.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_title(f"{result.case}: static equilibrium in wind", fontsize=10)
    # cross-section view of the bundle centre along the span, one curve per speed
    picks = np.unique(np.linspace(0, len(result.speeds) - 1, min(6, len(result.speeds)))
                      .round().astype(int))
    cmap = __import__("matplotlib").colormaps["viridis"]
    for i in picks:
        pos = model.section_X + model.sections(result.states[i])[:, :3]
        ax_shape.plot(pos[:, 1], pos[:, 2], "-" if len(pos) > 1 else "o",
                      color=cmap(i / max(1, len(result.speeds) - 1)),
                      label=f"{result.speeds[i]:g} m/s")
    ax_shape.set_xlabel("horizontal, downwind [m]")
    ax_shape.set_ylabel("height below supports [m]")
    ax_shape.set_aspect("equal", adjustable="datalim")
    ax_shape.legend(fontsize=7)
    ax_shape.set_title("the line seen along its axis", fontsize=10)
    return fig


def plot_equilibrium(ax, model) -> None:
    """The no-wind equilibrium along the span, from the untwisted catenary with the ice
    weight on the axes: its rotation (paper's sense) and the bundle centre's displacements.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    model : SpanModel
    """
    from icegallop.conventions import rotation_deg_from_theta_x

    st = model.structure
    rot = rotation_deg_from_theta_x(st.sections(st.settlement)[:, 3])
    ax.plot(st.section_X[:, 0], rot, color=COLORS["torsional"], label="rotation")
    eq = model.equilibrium_report()["stations"]
    for name, frac in (("mid", 0.5), ("quarter", 0.25)):
        ax.plot([frac * st.length], [eq[name]["rotation_deg"]], "o", color=COLORS["torsional"],
                mfc="white")
        ax.annotate(f"{eq[name]['rotation_deg']:+.2f}°", (frac * st.length,
                                                          eq[name]["rotation_deg"]),
                    textcoords="offset points", xytext=(4, 6), fontsize=7)
    ax.set_xlabel("position along span [m]")
    ax.set_ylabel("rotation [deg]", color=COLORS["torsional"])
    axd = ax.twinx()
    axd.plot(st.x, 1e3 * st.settlement[:, 2], color=COLORS["vertical"], lw=0.8,
             label="vertical")
    axd.plot(st.x, 1e3 * st.settlement[:, 1], color=COLORS["horizontal"], lw=0.8,
             label="horizontal")
    axd.set_ylabel("displacement [mm]")
    lo, hi = axd.get_ylim()
    axd.set_ylim(min(lo, -1.0), max(hi, 1.0))  # keep round-off from filling the axis
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = axd.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="best")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_title("no-wind equilibrium: twist of the ice's weight", fontsize=10)


def plot_gravity(result):
    """The hanging span without wind and the tension of one sub-conductor along it.

    Parameters
    ----------
    result : GravityResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax, axt) = figure(2, 1, figsize=(8, 5), sharex=True)
    if not result.summary:  # a model without weight
        ax.set_title(f"{result.case}: no weight, the rest state is u = 0", fontsize=10)
        return fig
    ds = result.model.gravity_dataset()  # the model's hanging line
    ax.plot(ds["x"].values, ds["z"].values, color="k")
    ax.set_ylabel("height below the supports [m]")
    ax.set_title(f"{result.case}: no-wind equilibrium, sag {result.sag_m:.3f} m, "
                 f"horizontal tension {result.horizontal_tension_n:.0f} N", fontsize=10)
    axt.plot(ds["x_element"].values, ds["tension_n"].values / 1e3, color="tab:red")
    axt.set_xlabel("position along the line [m]")
    axt.set_ylabel("tension of one sub-conductor [kN]")
    return fig
