"""The help the dashboard shows: a short explanation per view (its thesis section, how to read it)
and the glossary of the Help tab.

Plain data, no dash import: the "?" beside each view's title and the Help tab render it
(:mod:`dampviz.dashboard.views.help`), and the report (:mod:`dampviz.dashboard.report`) can cite
it. Each entry says what the view computes, where the method comes from in the thesis ("An
Investigation into the Damping of a V8 Supercar") and what to look at first; the glossary
defines the words the views use. Facts are the thesis' and dampviz's; the wording is dampviz's.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ViewHelp", "GlossaryEntry", "VIEW_HELP", "GLOSSARY", "view_help", "glossary_entry"]


@dataclass(frozen=True)
class ViewHelp:
    """The "?" text of one view.

    Attributes
    ----------
    key : str
        The view's short name (``"frf"``, ``"criterion"``, ...), a key of :data:`VIEW_HELP`.
    title : str
        The view's title as its tab shows it.
    thesis : str
        Where in the thesis the method is (chapter, section, equations, tables).
    summary : str
        One or two sentences: what the view computes.
    reading : tuple of str
        How to read it, most important first (a few short points).
    terms : tuple of str
        Glossary keys (:data:`GLOSSARY`) the view relies on.
    """

    key: str
    title: str
    thesis: str
    summary: str
    reading: tuple
    terms: tuple = ()


@dataclass(frozen=True)
class GlossaryEntry:
    """One word of the glossary.

    Attributes
    ----------
    key : str
        Short id (``"r"``, ``"cpl"``, ``"v_zone"``, ...).
    term : str
        The word as the views write it.
    text : str
        Its definition, a few sentences.
    thesis : str
        Where the thesis introduces it ("" when it is dampviz's own).
    """

    key: str
    term: str
    text: str
    thesis: str = ""


GLOSSARY = (
    GlossaryEntry(
        "r", "R (evaluation criterion)",
        "How much a tyre's load varies as the car runs over a rough road, as a share of the "
        "tyre's static load: the RMS of the dynamic tyre force divided by the static corner "
        "load. A tyre whose load varies less keeps more grip on average, so lower R is better. "
        "dampviz computes it two ways, named on every R figure: 'thesis' repeats the Appendix "
        "B script (road and wheel amplitudes band by band, phase dropped), 'spectral' uses the "
        "tyre deflection with its phase, which is the physically exact form. R needs a road "
        "spectrum (PSD) and the linear FRF of the car.",
        "chapter 4, eqs. 4.1-4.7 (after Sugasawa et al.)"),
    GlossaryEntry(
        "cpl", "CPL (contact patch load)",
        "The variation of the force in a tyre's contact patch while a seven-post rig shakes "
        "the car: dampviz reports its RMS in N (CPL_rms) and as a % of the tyre's static load "
        "(CPL_%), per tyre and as the mean of each axle. It means much the same as R but comes "
        "from a sine sweep of the posts instead of a road spectrum, and includes downforce. The "
        "thesis used a commercial rig whose exact CPL definition is not public; dampviz defines "
        "its own (stated under the rig view), so its numbers need not equal Table 5-1's.",
        "section 5.2, Table 5-1"),
    GlossaryEntry(
        "v_zone", "v_zone (low-speed zone boundary)",
        "The damper velocity that separates the histogram's low-speed zone from its high-speed "
        "zone. In the thesis it is the damper velocity caused by body roll on corner entry "
        "(section 6.1: peak lateral acceleration, the time to reach it and the roll gradient "
        "give about 15 mm/s at the front damper and 24 mm/s at the rear), not the damper's "
        "knee. dampviz offers that roll velocity (the default), the same calculation on a log's "
        "own lateral acceleration, the dampers' knees, or typed values, always at the damper.",
        "section 6.1, eqs. 6.1-6.7, Table 6-1"),
    GlossaryEntry(
        "rule_20", "20 % rule",
        "The histogram target for the front dampers of a V8 Supercar: the damper should move "
        "slower than v_zone in bump for about 20 % of the lap, and slower than v_zone in "
        "rebound for about another 20 %, with the whole histogram a symmetric bell. Too little "
        "time in the low-speed zones asks for more low-speed damping or less high-speed "
        "damping. No rule has been published for the rear, so the rear histograms show their "
        "shares without a verdict unless you type rear targets.",
        "section 6.3 (after Nowlan)"),
    GlossaryEntry(
        "eq_linear", "equivalent linear source",
        "The FRF, R, the rig's linear curves and the body modes need one linear damping "
        "coefficient per corner, but the clicked dampers are four-way and non-linear. The "
        "equivalent linear coefficient is the straight line through the origin that best "
        "matches the damper's force over the velocities it actually sees. Where those "
        "velocities come from is the source: 'motion' (the default) uses the damper velocities "
        "of the histogram source, the simulated lap or an uploaded log; 'Gaussian' assumes "
        "normally distributed velocities of a typed RMS; 'self-consistent' finds the RMS that "
        "the quarter car produces on the chosen road with that very coefficient. Every "
        "frequency-domain view names the source it used.",
        "dampviz's own; the linear studies of chapters 3-5 use linear dampers"),
    GlossaryEntry(
        "clicks", "clicks from closed",
        "An adjuster's position counted from fully closed: click 0 is the hardest (most "
        "damping), and each click open lowers the coefficient. The damper model (a click map "
        "per axle, from coefficients or from dyno sheets) turns clicks into coefficients at "
        "the damper; between tabulated clicks the map is interpolated monotonically.",
        "section 1.2 (the four adjusters)"),
    GlossaryEntry(
        "zeta", "damping ratio ζ",
        "How close a corner's damping is to critical: ζ = c_wheel / (2·√(k_wheel·m_corner)), "
        "with the damping and the spring rate taken at the wheel and the corner's sprung mass. "
        "Each of the damper's four zones has its own ζ. Nowlan's recommended ranges for a front "
        "damper are 0.5-1.2 (LS bump), 0.3-0.4 (HS bump), 0.3-0.7 (LS rebound) and 0.3-0.4 (HS "
        "rebound); nothing is published for the rear. The body modes' ζ (heave, pitch, roll) "
        "come from the whole car's eigenvalues instead, with the other corners, the tyres and "
        "the inertias included.",
        "eq. 1.3, Tables 7-1 and 7-2"),
    GlossaryEntry(
        "overdamped", "overdamped",
        "In vibration terms, a mode with ζ above 1: disturbed, it creeps back without "
        "oscillating, so it has no frequency. dampviz uses the word only in this sense and "
        "names such a mode once, with its ζ. Race engineers also say 'overdamped' for a car "
        "that simply has more damping than is fast; the thesis notes both uses.",
        "section 1.3.2"),
    GlossaryEntry(
        "damper_wheel", "at the damper / at the wheel",
        "The damper moves less than the wheel: the motion ratio MR is damper travel per wheel "
        "travel (0.63 front, 1 rear on the thesis car). A coefficient at the damper becomes "
        "c_damper·MR² at the wheel, a velocity at the damper v_damper/MR at the wheel. The "
        "engineer adjusts the damper, so dampviz shows damper values first and says which one "
        "every number is.",
        "section 1.3.3, eqs. 1.4-1.6"),
    GlossaryEntry(
        "ls_hs", "LS / HS, knee",
        "Low speed and high speed: the damper's force rises steeply up to the knee (bypass) "
        "velocity and more gently beyond it, separately in bump (compression, positive "
        "velocity) and rebound. The four slopes are the four adjusters. Low-speed damping "
        "controls body motion from roll and weight transfer; high-speed damping lets the wheel "
        "follow bumps.",
        "section 1.3.2, Figure 1-2, Table 6-2"),
    GlossaryEntry(
        "psd", "PSD (power spectral density)",
        "How a signal's mean square is spread over frequency: the area under the PSD between "
        "two frequencies is the signal's mean square in that band, so its units are the "
        "signal's squared per hertz (m²/Hz for a road, mm²/Hz for damper travel). The road "
        "PSD G(f) is the input of R; the spectrum tab estimates the PSD of damper travel or "
        "velocity from a log or the simulated lap by Welch's method (the record cut into "
        "overlapping windows whose spectra are averaged: a longer window resolves finer "
        "frequencies and averages fewer windows) and predicts it from the models as "
        "|H(f)|²·G(f).",
        "section 4.2, eqs. 4.2-4.3 (road PSD)"),
    GlossaryEntry(
        "baseline", "baselines A, B, C",
        "Three slots that hold a setup you pinned, to compare against. Only your own pin fills "
        "or changes a slot; applying an optimum, a sheet, a session file or the nearest clicks "
        "asks first which slot, if any, should keep the setup being replaced. A session file's "
        "own baselines fill only the slots that are empty; the slots you pinned stay. Pin, "
        "unpin and clear can be undone like a slider move.",
        ""),
)

_G = {g.key: g for g in GLOSSARY}

VIEW_HELP = {
    "frf": ViewHelp(
        "frf", "FRF",
        "chapters 2-3: quarter car (section 2.2, eq. 2.21), half car (section 2.3, eqs. "
        "2.42-2.55), frequency responses (section 3.2, Figures 3-1 to 3-6)",
        "How much each part of the car moves per metre of road input at each frequency, for "
        "the quarter-car and half-car models with linear dampers at the equivalent linear "
        "coefficients of your clicks; magnitude above, phase below.",
        ("The body peak (1-2 Hz) and the wheel-hop peak (10-12 Hz) are the two humps; more "
         "damping lowers both peaks but raises the wheel's response between them (the "
         "thesis' Figure 3-1).",
         "Marks show each oscillating mode at its damped frequency with its ζ; a mode that "
         "does not oscillate is listed once as overdamped.",
         "Dashed, dotted and dash-dot lines are the pinned baselines A, B and C; the info "
         "line names the equivalent linear source."),
        ("eq_linear", "zeta", "overdamped")),
    "criterion": ViewHelp(
        "criterion", "Evaluation criterion R",
        "chapter 4: load fluctuation rate (section 4.1, eqs. 4.1-4.7), road PSD (section 4.2), "
        "the iteration of section 4.3 (Table 4-2)",
        "R of the front and rear tyres against the damping at the wheel of one axle, the other "
        "held at its current equivalent linear value, on the road chosen in the left column; "
        "the R map over both axles; the section 4.3 iteration on a button.",
        ("Lower is better: the minimum of each curve is that axle's optimum for a straight, "
         "rough road.",
         "The curve is steeper on the soft side than on the hard side: being a little too "
         "hard costs less than being too soft.",
         "R ignores cornering, so it asks for less damping than a lap does (chapter 7); use it "
         "with the histograms, not instead of them."),
        ("r", "eq_linear")),
    "rig": ViewHelp(
        "rig", "Seven-post rig",
        "section 5.2 (Figures 5-3 to 5-6, Table 5-1)",
        "The car on four shaking posts (heave, pitch, roll or warp): the contact patch load of "
        "each tyre against frequency, CPL against damping, and the time-domain CPL of the "
        "actual non-linear dampers with lift-off and jacking.",
        ("As with R, the lowest CPL is best; the time-domain table is the one that includes "
         "the four-way dampers as clicked.",
         "CPL per click shows which single click on which adjuster lowers its axle's CPL.",
         "dampviz's rig is its own model: compare setups with it, do not expect Table 5-1's "
         "numbers."),
        ("cpl", "eq_linear")),
    "curves": ViewHelp(
        "curves", "Damper curves",
        "section 1.3.2 (Figure 1-2), eqs. 1.5-1.6, Table 6-2 (knees), Table 7-2 (Nowlan's "
        "bands)",
        "Force against velocity of each damper as clicked, at the damper or at the wheel, "
        "with the knees, the dyno points of the click map and Nowlan's damping-ratio bands "
        "shaded.",
        ("Bump (compression) is positive velocity and force, rebound negative.",
         "The slope below the knee is the low-speed coefficient, beyond it the high-speed one.",
         "A front curve inside its shaded band has a ζ within Nowlan's range for that zone."),
        ("ls_hs", "damper_wheel", "zeta")),
    "histograms": ViewHelp(
        "histograms", "Histograms",
        "section 6.3 (Figures 6-13 to 6-16, Appendix B.5); v_zone from section 6.1",
        "Damper-velocity histograms of the four corners over the simulated lap (it re-runs as "
        "you click) or an uploaded log, the low-speed zones shaded, the share of the lap in "
        "each zone and the 20 % rule's verdict at the front.",
        ("Read the front first: LS bump and LS rebound each about 20 % of the lap, the bell "
         "symmetric.",
         "Too little in the low-speed zones: more low-speed damping or less high-speed damping "
         "(the suggestion button re-simulates one click each way to check).",
         "The end bins gather everything beyond the range; the rear shows shares without a "
         "verdict."),
        ("v_zone", "rule_20", "damper_wheel")),
    "spectrum": ViewHelp(
        "spectrum", "Spectrum",
        "section 4.2 (road PSD, eqs. 4.2-4.3) through the quarter-car and half-car FRFs of "
        "sections 2.2-2.3 and 3.2 (Figures 3-1 to 3-6); the modes as in the FRF tab",
        "The PSD of each corner's damper travel (or velocity) at the damper, from the "
        "simulated lap or the uploaded log (with the histogram tab's mapping and trim), "
        "against what the half-car and quarter-car models predict on the chosen road at the "
        "current equivalent linear damping; vertical lines mark the models' damped modes and "
        "the table lists each corner's peaks beside the quarter car's.",
        ("Compare where the peaks are, not how tall: the body peak near 1-2 Hz and the "
         "wheel-hop peak near 10 Hz should sit near the models' mode lines if the vehicle "
         "file (springs, masses, tyre rate) is right.",
         "Below about 2 Hz a lap also holds roll and pitch from cornering, braking and "
         "downforce, which the road model leaves out: there the log and the models need not agree.",
         "More damping flattens and widens a peak; a log peak far from every mode line points "
         "at a wrong spring, motion ratio or mass in the vehicle file rather than at the "
         "dampers."),
        ("psd", "eq_linear", "damper_wheel")),
    "laptime": ViewHelp(
        "laptime", "Lap time",
        "section 6.2 (Figures 6-5, 6-6, 6-9); tyre load sensitivity, eq. 1.7",
        "A quasi-steady lap of the track with load-sensitive tyres, and a sweep that scales "
        "the damping to see how the lap time moves; the time lost per segment on the map.",
        ("Differences of a few milliseconds are within the model's tolerance: look at the "
         "trend, not the last digit.",
         "The model has no driver, no transients and no tyre temperature; the thesis found the "
         "fastest simulated lap can still be a poor setup (chapter 7)."),
        ("baseline",)),
    "optimise": ViewHelp(
        "optimise", "Optimiser",
        "section 6.2.3 (the optimisation toolbox, Tables 6-5 and 6-6) and section 6.3 (the "
        "rule it keeps); chapter 7 on why lap time alone is not enough",
        "A search over clicks that keeps the front histograms within the 20 % rule (the rear "
        "too, if you type rear targets) and lowers a weighted sum of CPL, R and lap time, each "
        "divided by its value at the start; the best candidates in a table, and Apply.",
        ("Every term is 1 at the start, so the start's objective is the sum of the weights and "
         "anything below it is better.",
         "A candidate that breaks the histogram rule never ranks above one that keeps it: the "
         "thesis' toolbox, which minimised lap time alone, found a fast setup whose front "
         "histograms were far from the rule.",
         "Apply asks which baseline slot, if any, keeps your current setup before the sliders "
         "move."),
        ("rule_20", "r", "cpl", "baseline")),
    "sheet": ViewHelp(
        "sheet", "Setup sheet",
        "Tables 6-5 to 6-9 (values at the damper and at the wheel)",
        "The setup per corner: clicks, coefficients at the damper and at the wheel, knees, "
        "wheel rate and ζ; exports as the exact sheet (CSV, Excel), as a tidy CSV for pandas "
        "or a spreadsheet, and as a printable report.",
        ("The exact sheet reads back into the same setup; the tidy CSV is one long table, one "
         "row per corner and adjuster (and per pinned baseline).",
         "Print gives the A4 report with every view's plot."),
        ("clicks", "damper_wheel", "baseline")),
    "zeta": ViewHelp(
        "zeta", "Damping ratios",
        "eq. 1.3 (section 1.3.2), Tables 7-1 and 7-2 (Nowlan's ranges)",
        "Each corner's ζ in its four zones, from the clicked coefficients at the wheel, with "
        "Nowlan's ranges beside the front corners; and the ζ of the body's heave, pitch and "
        "roll modes from the whole car at the equivalent linear coefficients.",
        ("The corner ζ is what engineers quote; a front zone outside Nowlan's range is marked "
         "low or high.",
         "The body modes include the tyres and the other corners; an overdamped mode is named "
         "once, with its ζ and no frequency.",
         "No range is published for the rear: its corners show ζ alone."),
        ("zeta", "overdamped", "eq_linear")),
}


def view_help(key) -> ViewHelp:
    """The :class:`ViewHelp` of view ``key``; KeyError naming the known views otherwise."""
    try:
        return VIEW_HELP[key]
    except KeyError:
        raise KeyError(f"no help for view {key!r}; known: {sorted(VIEW_HELP)}") from None


def glossary_entry(key) -> GlossaryEntry:
    """The :class:`GlossaryEntry` of ``key``; KeyError naming the known keys otherwise."""
    try:
        return _G[key]
    except KeyError:
        raise KeyError(f"no glossary entry {key!r}; known: {sorted(_G)}") from None
