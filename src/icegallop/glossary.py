"""The words of icegallop's outputs, one sentence each, for line engineers.

One source for three places: ``icegallop glossary [TERM]`` prints it, the benchmark
report ends with it, and ``docs/glossary.md`` is written from it
(``python -m icegallop.glossary > docs/glossary.md``; a test keeps the two equal).
"""

from __future__ import annotations

import html
import re

#: term -> its explanation, in the order of the glossary (grouped by topic)
TERMS: dict[str, str] = {
    # --- the line
    "bundle": "The sub-conductors of one phase held together by spacers (a twin, triple, "
              "quad bundle, ...); its section is the figure the sub-conductors make.",
    "sub-conductor": "One conductor of a bundle; tensions, masses and coefficients in "
                     "icegallop are per sub-conductor.",
    "equivalent single conductor": "The paper's model of a bundle without spacers: the "
                                   "bundle section is rigid at every node, so the whole "
                                   "bundle moves as one conductor with the sub-conductors' "
                                   "combined properties.",
    "sag": "The depth of the conductor below the straight line between its supports, at "
           "midspan, without wind.",
    "horizontal tension": "The horizontal component of a sub-conductor's tension, the same "
                          "all along a level span at rest; the tension at the supports is "
                          "larger by the weight of the conductor hanging below them.",
    "rated strength": "The tensile force at which a conductor is rated to break (RTS), from "
                      "its standard; lines are strung at 15 to 25 % of it.",
    "ice angle": "The angle of the ice accretion's chord to the horizontal, positive when "
                 "its windward end points up (the paper's −10° and +10°).",
    "angle of attack": "The angle between the wind the iced conductor feels (its own motion "
                       "included) and the chord of its ice; the coefficient tables are "
                       "functions of it.",
    "quasi-steady aerodynamics": "The forces at each instant are those measured in a "
                                 "steady wind tunnel at the angle of attack and relative "
                                 "speed of that instant: good for galloping, whose periods "
                                 "are long compared with the time air takes to pass the "
                                 "conductor.",
    "drag, lift, moment coefficients": "C_D, C_L and C_M: the wind forces along and across "
                                       "the relative wind and the twisting moment, per unit "
                                       "length, divided by the dynamic pressure and the "
                                       "diameter (C_M by its square).",
    # --- modes and stability
    "mode": "A shape in which the span vibrates freely at one frequency; icegallop names it "
            "by its number of loops and its main motion, e.g. 2-loop vertical.",
    "loop": "One half wave of a mode along the span between two points at rest (nodes); a "
            "2-loop mode moves the two half spans in opposite directions.",
    "antinode": "The point of a loop that moves most (midspan for 1 and 3 loops, the "
                "quarter points for 2); midspan values miss the motion of modes with a "
                "node there.",
    "damping ratio": "The fraction of critical damping of a mode (ζ); with wind it is the "
                     "structural damping minus what the wind feeds in, and a negative value "
                     "means the mode grows: it gallops.",
    "Rayleigh damping": "Structural damping proportional to the mass and the stiffness, "
                        "C = αM + βK, fitted to damping ratios at two frequencies "
                        "([damping] frequencies and ratios).",
    "onset": "The lowest wind speed at which a mode's damping ratio becomes negative: above "
             "it, the span gallops.",
    "Den Hartog criterion": "The classic onset condition for vertical galloping, "
                            "dC_L/dα + C_D < 0: the lift falls with the angle of attack "
                            "faster than the drag resists.",
    "lead-in speeds": "Wind speeds below the first requested one that the stability "
                      "analysis visits, unreported, so that it can follow the modes up from "
                      "zero wind and keep their names.",
    "MAC": "Modal assurance criterion: how alike two mode shapes are, from 0 (nothing in "
           "common) to 1 (the same shape); icegallop uses it to follow a mode from one wind "
           "speed to the next.",
    "aeroelastic frequency": "The frequency of a mode in wind, shifted from its no-wind "
                             "value by the wind's stiffness.",
    # --- the three methods
    "time domain": "A simulation of the full nonlinear model step by step in time from a "
                   "small kick (the CRIEPI method): what the span does, started that way.",
    "Newmark method": "The step-by-step integration of the time domain (trapezoidal rule, "
                      "or HHT-α with a little numerical damping), with Newton iterations "
                      "at every step.",
    "real-time factor": "Simulated seconds per second of computing: 40 means 800 s of "
                        "galloping are computed in 20 s.",
    "settled": "A time-domain run is settled when the peak-to-peak of the two halves of the "
               "last quarter of the run agree within 5 %: the motion has reached a steady "
               "oscillation, and its amplitude can be quoted.",
    "windows": "An unsettled run's last quarter cut into stretches of about ten periods; "
               "the smallest and largest peak-to-peak over them is the range to quote.",
    "spread": "The largest minus the smallest peak-to-peak over the windows, over their "
              "median: near 0 for a steady oscillation.",
    "peak-to-peak": "The largest minus the smallest value of a motion (ptp) over the part "
                    "of the record considered: twice the amplitude of a sine.",
    "dynamic tension": "The axial force of a sub-conductor as it changes during the "
                       "motion, reported at the supports and the stations as its mean, "
                       "min, max and peak-to-peak (the range fittings and insulators see).",
    "support reaction": "The force of a support (the clamp at a tower) on the line along, "
                        "across and up, over the motion; the tower carries the opposite.",
    "phase": "One bundle of a circuit on the same towers as the others ([[phase]] entries: "
             "A, B, C, an earth wire); modes in which two phases move are 'in phase' or "
             "'out of phase' by the sign of their vertical motion.",
    "detuning pendulum": "A weight on an arm clamped to the bundle (type 'pendulum'): it "
                         "adds rotary inertia and, hanging, a gravity stiffness to the "
                         "bundle's twist, shifting the torsional frequencies away from the "
                         "vertical ones.",
    "torsional damper": "A body turning about the line on a damped elastic joint at the "
                        "bundle (type 'torsional_damper'): tuned near a torsional mode, the "
                        "bundle's twist drives it and its joint's dashpot takes energy "
                        "from the twist, splitting the mode into two damped ones (a tuned "
                        "mass damper on the torsion).",
    "interphase spacer": "An insulating rod between two phases (type 'interphase'), hinged "
                         "at both ends: it holds them apart when they gallop against each "
                         "other and leaves them alone when they move alike.",
    "air-flow spoiler": "A helical rod wound on the conductor over a stretch of the span "
                        "(type 'spoiler') that breaks up the flow over the ice: there the "
                        "wind sees another coefficient table.",
    "galloping ellipse": "The ellipse a galloping conductor's cross-section traces (from "
                         "a run: the principal axes of its trace, holding every point), or "
                         "the one a design method draws about it from the sag and diameter "
                         "(CIGRE TB 322, REA single loop (Davison) and double loop (Toye)).",
    "clearance": "The smallest surface-to-surface distance between two phases (or a phase "
                 "and the earth wire) while galloping; the margin is it minus the required "
                 "electrical clearance of the case's [clearance] section.",
    "energy method": "The POLIMI method: for each unstable mode, the amplitude at which "
                     "the energy the wind feeds in over a cycle equals what the damping "
                     "takes out, assuming the span moves in that one mode.",
    "energy balance": "See energy method.",
    "verdict": "What the full model says of an energy-method cycle, from its Floquet "
               "multipliers: can exist, other modes grow, or own amplitude grows.",
    "can exist": "Verdict: nothing grows on the cycle, so the span can keep it (it is a "
                 "stable motion of the full model, to the energy method's accuracy).",
    "other modes grow": "Verdict: on the cycle another mode grows, so the span moves away "
                        "from it — the cycle cannot be observed and its amplitude is not "
                        "a galloping amplitude.",
    "own amplitude grows": "Verdict: the cycle is unstable in its own mode (it grows or "
                           "decays away from the balanced amplitude).",
    "not assessed": "Verdict not computed (only the cycles at the speeds asked for are "
                    "judged).",
    "limit cycle": "A periodic motion that the span returns to after small disturbances "
                   "(a stable one) or leaves (an unstable one); galloping at a steady "
                   "amplitude is a stable limit cycle.",
    "periodic orbit": "An exactly periodic motion of the full nonlinear model, found by "
                      "shooting; a limit cycle of exactly the model the time domain "
                      "integrates.",
    "shooting": "Finding a periodic orbit by adjusting a start and a period until one "
                "period of time domain returns to the start.",
    "Floquet multiplier": "How a small disturbance of a periodic orbit grows (modulus above "
                          "1) or decays (below 1) over one period; the orbit is stable "
                          "when all lie inside the unit circle.",
    "trivial multiplier": "The Floquet multiplier equal to 1 of a shift along the orbit "
                          "itself, which neither grows nor decays; it is left out of the "
                          "stability test.",
    "stable orbit": "A periodic orbit whose Floquet multipliers (but the trivial one) all "
                    "have modulus below 1: a motion the span can keep, and the amplitude "
                    "to quote.",
    "branch": "The family of periodic orbits of one mode followed as the wind speed "
              "changes, from its Hopf point upwards.",
    "Hopf point": "The wind speed where a mode's damping crosses zero and a branch of "
                  "periodic orbits starts with zero amplitude: the onset of that mode.",
    "bifurcation": "A wind speed at which a branch changes character: a fold, a torus or "
                   "a period doubling.",
    "fold": "A wind speed where a branch turns back (two orbits meet and vanish): the "
            "amplitude can jump there, and hysteresis between wind rising and falling "
            "follows.",
    "torus": "A Neimark–Sacker bifurcation: a pair of Floquet multipliers leaves the unit "
             "circle and the orbit gives way to a motion with two frequencies that never "
             "settles to one period (it wanders).",
    "Neimark–Sacker": "See torus.",
    "period doubling": "A Floquet multiplier passes −1: the orbit gives way to one that "
                       "repeats only every two periods.",
    # --- wind
    "turbulence intensity": "The standard deviation of the wind speed over its mean (I_u); "
                            "open country has 0.1 to 0.2.",
    "ensemble": "Runs that differ only by the seed of their turbulent wind (and kick): "
                "their statistics, not one run, describe the response to turbulence.",
    "yaw": "The angle between the wind and the normal to the span; only the normal "
           "component loads the conductor.",
}

#: the verdicts of the energy method's cycles, in a few words for one-line outputs
VERDICT_WORDS = {"can exist": "the span can keep it",
                 "other modes grow": "it cannot be observed",
                 "own amplitude grows": "unstable in its own mode",
                 "not assessed": "not judged"}


def lookup(term: str) -> list[tuple[str, str]]:
    """The entries whose term contains ``term`` (case and dashes ignored)."""
    def key(text: str) -> str:
        return re.sub(r"[\s\-–_]+", " ", text.lower()).strip()

    want = key(term)
    exact = [(t, d) for t, d in TERMS.items() if key(t) == want]
    return exact or [(t, d) for t, d in TERMS.items() if want in key(t)]


def markdown() -> str:
    """``docs/glossary.md``."""
    out = ["# Glossary", "",
           "The words of icegallop's outputs, one sentence each (`icegallop glossary TERM` "
           "prints one; the benchmark report ends with them).", ""]
    for term, text in TERMS.items():
        out.append(f"**{term}**: {text}")
        out.append("")
    return "\n".join(out)


def html_section() -> str:
    """The glossary as a section of an HTML report."""
    items = "".join(f"<dt>{html.escape(t)}</dt><dd>{html.escape(d)}</dd>"
                    for t, d in TERMS.items())
    return f"<h2 id='glossary'>Glossary</h2><dl class='glossary'>{items}</dl>"


if __name__ == "__main__":  # pragma: no cover
    print(markdown(), end="")
