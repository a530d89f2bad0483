#!/usr/bin/env python3
"""Every table of docs/validation.md, from the committed data under docs/validation/.

    python3 scripts/validation_tables.py [NAME ...]            print tables (all without NAME)
    python3 scripts/validation_tables.py --list                the tables' names
    python3 scripts/validation_tables.py --check docs/validation.md
    python3 scripts/validation_tables.py --write docs/validation.md

In the report each generated table stands between two comment lines,

    <!-- table: NAME (scripts/validation_tables.py) -->
    | ... |
    <!-- end table -->

`--check` regenerates every marked table and exits 1 with a diff naming the table where one
differs from the report, where a marker names no table of this script, or where a table of this
script has no marker; `--write` rewrites the marked tables in place. `--data DIR` reads another
copy of docs/validation/ (default: the docs/validation/ beside the report, or of this checkout).

What each table reads: a study's study.csv (one row per point: the point's summary.json, see
cases/studies/README.md), the points' analysis tables (analysis/*.csv.gz), time series
(timeseries.csv.gz), logs (wetdem.log, failed.txt), and scripts/table3.py and
scripts/bridge_pdfs.py for Table 3 and the bridge-volume PDFs. Where a study has replicates
(`replicates = N`), its study_replicates.csv (the mean, `_se` and `_n` of every column over the
seeds) is read too, and the tables that know it gain the replicates' columns once it exists.

Standard library only (csv, gzip, json), so that any python3 runs it (the ctest
docs_validation_tables_current runs --check).
"""
import argparse
import csv
import difflib
import gzip
import json
import math
import os
import re
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bridge_pdfs  # noqa: E402  (stdlib only for its numbers)
import table3  # noqa: E402

GENERATOR = "scripts/validation_tables.py"
# a marker may be indented (a table inside a list item): the table then carries the indent
MARK = re.compile(r"^([ \t]*)<!-- table: (\S+) \(scripts/validation_tables\.py\) -->\n(.*?)"
                  r"^\1<!-- end table -->$", re.M | re.S)

DATA = None  # docs/validation, set in main()


# ----------------------------------------------------------------------------------------------
# reading

def path(*parts):
    return os.path.join(DATA, *parts)


_studies = {}


def study(name):
    """{point: row} of docs/validation/<name>/study.csv, in the file's order."""
    if name not in _studies:
        with open(path(name, "study.csv")) as f:
            _studies[name] = {r["point"]: r for r in csv.DictReader(f)}
    return _studies[name]


def replicates(name):
    """{point: row} of docs/validation/<name>/study_replicates.csv, or {} where there is none."""
    p = path(name, "study_replicates.csv")
    if not os.path.exists(p):
        return {}
    with open(p) as f:
        return {r["point"]: r for r in csv.DictReader(f)}


def num(row, column):
    v = row.get(column, "")
    try:
        return float(v)
    except ValueError:
        return float("nan")


def table_file(p):
    """Rows of a CSV or CSV.gz with '#' comment lines, as dicts of floats (nan for text)."""
    for q in (p, p + ".gz") if not p.endswith(".gz") else (p,):
        if os.path.exists(q):
            opener = gzip.open if q.endswith(".gz") else open
            with opener(q, "rt") as f:
                lines = [line for line in f if not line.startswith("#")]
            out = []
            for r in csv.DictReader(lines):
                d = {}
                for k, v in r.items():
                    try:
                        d[k] = float(v)
                    except (TypeError, ValueError):
                        d[k] = float("nan")
                out.append(d)
            return out
    return None


def header_comment(p):
    for q in (p, p + ".gz"):
        if os.path.exists(q):
            opener = gzip.open if q.endswith(".gz") else open
            with opener(q, "rt") as f:
                first = f.readline()
            return first if first.startswith("#") else ""
    return ""


def point_file(study_name, point, *parts):
    return path(study_name, "points", point, *parts)


def timeseries(study_name, point):
    return table_file(point_file(study_name, point, "timeseries.csv"))


def read_text(p):
    with open(p) as f:
        return f.read()


# ----------------------------------------------------------------------------------------------
# formatting

SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(x, digits=2):
    """6.11·10⁻⁵"""
    if x == 0:
        return "0"
    e = int(math.floor(math.log10(abs(x))))
    m = x / 10 ** e
    if round(m, digits) >= 10:
        m, e = m / 10, e + 1
    return f"{m:.{digits}f}·10" + str(e).translate(SUPERSCRIPT)


def f(x, spec):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return format(x, spec)


def thousands(x):
    return f(x, ",.0f")


def signed(x, spec=".2f"):
    return ("+" if x >= 0 else "−") + format(abs(x), spec)


def minus(text):
    """A typographic minus for negative numbers in prose-like cells."""
    return text.replace("-", "−") if text.startswith("-") else text


def md(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def pm_se(rep_row, column, spec=".2f"):
    """'37.18 ± 0.12 (3)': a replicates' mean with its standard error over the seeds, or '–'."""
    if not rep_row:
        return "–"
    mean, se, n = (rep_row.get(column, ""), rep_row.get(column + "_se", ""),
                   rep_row.get(column + "_n", ""))
    if mean == "":
        return "–"
    text = format(float(mean), spec)
    if se != "":
        text += " ± " + format(float(se), spec)
    if n != "":
        text += f" ({int(float(n))})"
    return text


def mean_in(rows, column, lo, hi, lo_open=False):
    vals = [r[column] for r in rows
            if (r["time"] > lo + 1e-9 if lo_open else r["time"] >= lo - 1e-9)
            and r["time"] <= hi + 1e-9 and not math.isnan(r[column])]
    return statistics.fmean(vals) if vals else float("nan")


def line_fit(xs, ys):
    """Least-squares slope and intercept."""
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    slope = sxy / sxx
    return slope, my - slope * mx


# ----------------------------------------------------------------------------------------------
# labels

CAPILLARY_LABEL = {"case2": "case 2", "case3": "case 3", "case4": "case 4", "case5": "case 5",
                   "case6": "case 6", "case7": "case 7", "case7x1.5": "case 7 × 1.5",
                   "case7x2": "case 7 × 2", "case7x3": "case 7 × 3"}
CAPILLARY_REPLICATES = "capillary_replicates"  # the study with seeds 1-3 of cases 2-7


def lp_point(rule, cd, beta):
    return f"rule{rule}_cd{cd}_beta{beta}"


BETAS = ["0.03", "0.058", "0.2", "0.6", "2"]
CDS = ["0", "0.5", "1"]


# ----------------------------------------------------------------------------------------------
# the tables, in the report's order

TABLES = {}


def table(name):
    def register(fn):
        TABLES[name] = fn
        return fn
    return register


STUDY_LINES = [
    # study, what its points are (the counts come from study.csv)
    ("capillary", "cases 2–7, case 7 × 1.5, × 2, × 3"),
    ("dry_speed", "5, 25, 45 RPM"),
    ("wall_friction", "5, 25 and 45 RPM × μ_pw 0.2, 0.3, 0.4, 0.8"),
    ("time_step", "dt = 0.5–4 µs"),
    ("liquid_parameters", "β ∈ {0.03, 0.058, 0.2, 0.6, 2} × C_D ∈ {0, 0.5, 1} × both rules"),
    ("wall_bridges", "none, α = 0, 0.25, 0.5, 1, 1.5, 2"),
    ("case7_long", "case 7 for 100 s"),
]


@table("studies")
def t_studies():
    rows = []
    total = n_finished = n_failed = 0
    for name, points in STUDY_LINES:
        with open(path(name, "study.json")) as fh:
            thesis = json.load(fh).get("thesis", "").replace("-", "–")
        st = study(name)
        finished = sum(r["status"] == "finished" for r in st.values())
        failed = [p for p, r in st.items() if r["status"] == "failed"]
        total += len(st)
        n_finished += finished
        n_failed += len(failed)
        rows.append([f"[{name}](validation/{name}/study.csv)", thesis, points, finished,
                     ", ".join(f"`{p}`" for p in failed) or "–", len(st)])
    rows.append(["all", "", "", n_finished, n_failed, total])
    return md(["study", "thesis", "points", "finished", "failed", "of"], rows)


# The studies that answer the referee's points (replicates, the alpha reading), still running:
# their points, finished and not, from study.csv.
REFEREE_STUDY_LINES = [
    ("capillary_replicates", "cases 2–7 × seeds 1–3 (seed 1: the capillary study's points)"),
    ("alpha_reading", "cases 2–7 × α = 0.5 and no wall bridges"),
]


@table("referee_studies")
def t_referee_studies():
    rows = []
    for name, points in REFEREE_STUDY_LINES:
        st = study(name)
        finished = [p for p, r in st.items() if r["status"] == "finished"]
        rows.append([f"[{name}](validation/{name}/study.csv)", points, len(finished), len(st),
                     ", ".join(f"`{p}`" for p in finished) or "–"])
    return md(["study", "points", "finished", "of", "the finished points"], rows)


def log_sessions(study_name, point):
    """The binaries of a point's sessions, in order, from its wetdem.log."""
    p = point_file(study_name, point, "wetdem.log")
    if not os.path.exists(p):
        return []
    out = []
    for line in read_text(p).splitlines():
        m = re.match(r"command: (\S+)", line)
        if m:
            b = os.path.basename(m.group(1))
            out.append(b.split("-", 1)[1] if b.startswith("wetdem-") else "bin/wetdem")
    return out


@table("builds")
def t_builds():
    groups = {}
    order = []
    for name, _ in STUDY_LINES:
        for point in study(name):
            sessions = log_sessions(name, point)
            # consecutive sessions of one build once
            runs = [b for i, b in enumerate(sessions) if i == 0 or b != sessions[i - 1]]
            summary = point_file(name, point, "summary.json")
            analysed = ""
            if os.path.exists(summary):
                with open(summary) as fh:
                    analysed = json.load(fh).get("wetdem_commit", "")[:7]
            key = (name, tuple(runs), analysed)
            if key not in groups:
                groups[key] = []
                order.append(key)
            groups[key].append(point)
    rows = []
    for key in order:
        name, runs, analysed = key
        pts = groups[key]
        points = "all " + str(len(pts)) if len(pts) == len(study(name)) else ", ".join(
            f"`{p}`" for p in pts)
        rows.append([name, points,
                     " → ".join(f"`{b}`" for b in runs) or "–",
                     f"`{analysed}`" if analysed else "not recorded"])
    return md(["study", "points", "sessions, in order (`wetdem.log`: the binary of each)",
               "analysed by (`summary.json`'s `wetdem_commit`)"], rows)


# --- the verdicts at a glance: the words are the report's, the numbers the data's --------------

ANCHOR = {
    1: "1-the-dry-angle-of-repose-rises-with-the-rotation-speed-5-25-45-rpm",
    2: "2-dry-flow-speed-and-granular-temperature-rise-with-speed-the-flowing-layer-widens",
    3: "3-a-larger-wall-friction-raises-the-dry-angle-slightly-about-3-from-03-to-08-at-45-rpm",
    4: "4-dt--5-µs-is-unstable-the-mean-angle-converges-below-about-35-µs",
    5: "5-for-c_d--0-and-05-the-angle-does-not-change-with-β-for-c_d--1-it-falls-by-under-2",
    6: "6-the-bridge-volume-pdfs-figures-1618-20",
    7: "7-wall-bridges-with-α--05-do-not-change-the-angle-larger-α-makes-particles-stick",
    8: "8-the-angle-rises-with-the-capillary-force-cases-27-its-std-grows-for-stronger-forces",
    9: "9-low-capillary-force-the-liquid-gathers-in-the-beds-centre-high-force-the-centre-ends-drier",
    10: "10-the-liquid-leaves-the-region-of-highest-strain-rate-that-region-moves-to-the-centre-"
        "with-the-force-the-beds-bottom-cools-and-the-flowing-layer-thickens",
}


def span(values, spec=".1f"):
    return f"{min(values):{spec}}–{max(values):{spec}}"


@table("verdicts")
def t_verdicts():
    dry, wf, tstep = study("dry_speed"), study("wall_friction"), study("time_step")
    lp, wb, cap = study("liquid_parameters"), study("wall_bridges"), study("capillary")
    lg = study("case7_long")["case7_100s"]
    a = lambda r: num(r, "angle_of_repose_mean")  # noqa: E731
    c = lambda r: num(r, "angle_of_repose_central_mean")  # noqa: E731
    rows = []
    d5, d25, d45 = dry["rpm5"], dry["rpm25"], dry["rpm45"]
    rows.append((1, "dry angle rises with speed", "agrees in trend",
                 f"{a(d5):.2f}°, {a(d25):.2f}°, {a(d45):.2f}° at 5, 25, 45 RPM; the experiment's "
                 "values are not in the thesis' text"))
    t_ratio = num(d45, "migration.temperature_lower_half") / num(d5, "migration.temperature_lower_half")
    rows.append((2, "dry flow speed, temperature, layer", "agrees in trend",
                 f"top speed {num(d5, 'maps.flow_speed_max'):.2f} → "
                 f"{num(d45, 'maps.flow_speed_max'):.2f} m/s, layer "
                 f"{num(d5, 'migration.flowing_layer_depth') * 1e3:.0f} → "
                 f"{num(d45, 'migration.flowing_layer_depth') * 1e3:.0f} mm, lower half's "
                 f"temperature {t_ratio:.0f}-fold"))
    up = round(a(wf["rpm45_mu0.8"]), 2) - round(a(wf["rpm45_mu0.3"]), 2)
    ce = round(c(wf["rpm45_mu0.8"]), 2) - round(c(wf["rpm45_mu0.3"]), 2)
    rows.append((3, "wall friction raises the angle", "agrees in trend; in size over the central "
                 "window†", f"+{ce:.2f}° (central†) and +{up:.2f}° (upper) from μ_pw 0.3 to 0.8 at "
                 "45 RPM, against \"about 3°\""))
    fin = [r for r in tstep.values() if r["status"] == "finished"]
    spread = (max(a(r) for r in fin) - min(a(r) for r in fin)) / min(
        num(r, "angle_of_repose_std") for r in fin)
    rows.append((4, "time step", "agrees on the convergence; differs on the limit",
                 f"the angle is the same within {spread:.1f} std from 0.5 to 3.5 µs; the fill "
                 "blows up from 3.9 µs, a settled, flowing bed from 4.0 µs (`time_step_limit`), "
                 "the thesis' bed between 4 and 5 µs"))

    def fall(rule, col, cd="1"):
        low = [col(lp[lp_point(rule if b not in ("0.03", "0.058") else "altered", cd, b)])
               for b in ("0.03", "0.058", "0.2")]
        end = col(lp[lp_point(rule, cd, "2")])
        return [x - end for x in low]
    fa_c, fo_c = fall("altered", c), fall("original", c)
    f_up = fall("altered", a) + fall("original", a)
    rows.append((5, "angle against β and C_D", "agrees (both rules) over the central window†; for "
                 "C_D = 1 in trend over the upper one",
                 f"C_D = 0 and 0.5 flat in β; C_D = 1 falls from β ≤ 0.2 to β = 2 by "
                 f"{span(fa_c)}° (altered rule) and {span(fo_c)}° (original) over the central "
                 f"window†, {span(f_up)}° over the upper one; the rule moves the angle under a std"))
    ratio = lambda rule, b: (num(lp[lp_point(rule, "0.5", b)], "bridges.bridges_in_pdf_per_frame")  # noqa: E731
                             / num(lp[lp_point(rule, "1", b)], "bridges.bridges_in_pdf_per_frame"))
    rows.append((6, "bridge-volume PDFs", "agrees (both rules), except the run time",
                 "the V_max peaks, the halving peaks of C_D = 0, one exponential shape for "
                 f"C_D = 0.5, {ratio('altered', '0.6'):.1f}–{ratio('altered', '2'):.1f}× (altered "
                 f"rule) and {ratio('original', '0.6'):.1f}–{ratio('original', '2'):.1f}× "
                 "(original) fewer bridges for C_D = 1 at β = 0.6–2, fewer very large ones under "
                 "the altered rule; β = 2 is no slower (a cost of the thesis' search, not of the "
                 "model)"))
    low_alpha = [a(wb[p]) for p in ("alpha0", "alpha0.25", "alpha0.5", "alpha1", "none")]
    rows.append((7, "wall bridges α", "agrees for α ≤ 0.5 (and to α = 1); sticking starts at "
                 "α = 1.5–2, not above 0.5",
                 f"the angle within {max(low_alpha) - min(low_alpha):.1f}° for α = 0–1 and without "
                 f"wall bridges; beads ride the wall at α = 2 (std "
                 f"{num(wb['alpha2'], 'angle_of_repose_std'):.1f}°); the thesis' α likely scaled "
                 "the sphere–plane force, 2 F_c, so its 0.5 is wetdem's 1"))
    grow = num(cap["case7x3"], "angle_of_repose_std") / num(cap["case7"], "angle_of_repose_std")
    rows.append((8, "angle against capillary force", "agrees in trend over the central window† "
                 "(cases 2–7) and by the steepest stretch† of the surface; disagrees over the "
                 "upper window (the thesis' measure), and over the central one† for the stronger "
                 "forces; the std agrees",
                 "a cohesive bed's mean surface is convex, and the upper window catches its "
                 f"shoulder; the std grows {grow:.0f}-fold from case 7 to 3× its force, where the "
                 "bed moves in clumps"))
    rows.append((9, "liquid in the bed's core", "agrees",
                 f"core {num(cap['case2'], 'migration.core_liquid'):.2f} of the mean in case 2 and "
                 f"{num(cap['case7'], 'migration.core_liquid'):.2f} in case 7 over 4–10 s; case 7's "
                 f"core {num(lg, 'migration.core_liquid'):.2f} over 94–100 s, level from about "
                 f"20 s, still wetter than case 2's outer fifth "
                 f"({num(cap['case2'], 'migration.outer_liquid'):.2f})"))
    rows.append((10, "strain rate, temperature, layer", "agrees from case 2 to case 7, three of "
                 "the four parts to 7 × 2", "the high-strain region stops moving inwards beyond "
                 "case 7; at 3× case 7's force, where the bed moves in clumps, three parts turn "
                 "back; the ruptures agree as the engine counts them (a count added after the "
                 "frame comparison had disagreed)"))
    return md(["finding", "verdict", "in short (the sections below give the numbers and the "
               "reasons)"], [[f"[{n}](#{ANCHOR[n]}) {what}", verdict, short]
                             for n, what, verdict, short in rows])


# --- finding 1 and 2 --------------------------------------------------------------------------

@table("dry_speed")
def t_dry_speed():
    dry, cap = study("dry_speed"), study("capillary")
    rows = []
    for label, r in (("5 RPM (dry)", dry["rpm5"]), ("25 RPM (dry)", dry["rpm25"]),
                     ("25 RPM (case 2, F_c = 0)", cap["case2"]), ("45 RPM (dry)", dry["rpm45"])):
        rows.append([label, f(num(r, "angle_of_repose_mean"), ".2f"),
                     f(num(r, "angle_of_repose_std"), ".2f"),
                     f(num(r, "angle_of_repose_central_mean"), ".2f"),
                     f(num(r, "maps.flow_speed_max"), ".3f"),
                     f(num(r, "migration.flowing_layer_depth") * 1e3, ".1f"),
                     sci(num(r, "migration.temperature_lower_half"))])
    return md(["point", "angle, upper window [°]", "std", "angle, central window† [°]",
               "largest flow speed [m/s]", "flowing layer [mm]",
               "granular temperature, lower half [m²/s²]"], rows)


# --- start-up: thesis Figures 5, 6 and 10 -----------------------------------------------------

FILL_HEIGHT_35 = None  # computed below


def segment_fraction(h, radius):
    """The fraction of a circle of `radius` below a chord at height h above its lowest point."""
    d = radius - h
    area = radius ** 2 * math.acos(d / radius) - d * math.sqrt(radius ** 2 - d ** 2)
    return area / (math.pi * radius ** 2)


def height_of_fraction(fraction, radius):
    lo, hi = 0.0, 2 * radius
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if segment_fraction(mid, radius) < fraction:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def at_time(rows, t):
    return min(rows, key=lambda r: abs(r["time"] - t))


@table("fill_level")
def t_fill_level():
    rows = []
    for st, point, label in (("dry_speed", "rpm25", "dry (dry_speed, all three speeds)"),
                             ("capillary", "case4", "wet, case 4"),
                             ("capillary", "case7", "wet, case 7")):
        r = study(st)[point]
        radius = 0.5 * num(r, "case.drum_diameter")
        rp = num(r, "case.particle_radius")
        rows_a = table_file(point_file(st, point, "analysis", "angle_of_repose.csv"))
        start = num(r, "case.rotation_start")
        a = at_time(rows_a, start)
        # the fitted surface line v = a + b u at the drum's axis (u = 0): the height of the
        # surface particles' centres; the bed's top lies r_p above them
        centre = radius + a["intercept"]
        top = centre + rp
        rows.append([label, f"{a['time']:.2f}", minus(f(a["angle_of_repose"], ".1f")),
                     f(centre * 1e3, ".1f"), f(top * 1e3, ".1f"),
                     f(100 * segment_fraction(centre, radius), ".1f"),
                     f(100 * segment_fraction(top, radius), ".1f")])
    r = study("dry_speed")["rpm25"]
    radius = 0.5 * num(r, "case.drum_diameter")
    h35 = height_of_fraction(0.35, radius)
    n, rp, length = num(r, "case.particles"), num(r, "case.particle_radius"), num(r, "case.drum_length")
    solid = n * 4.0 / 3.0 * math.pi * rp ** 3 / (math.pi * radius ** 2 * length)
    rows.append(["the thesis' 35 % line (segment area)", "", "", f"{h35 * 1e3:.1f}", "", "35.0", ""])
    rows.append([f"(the beads' own volume: {100 * solid:.1f} % of the drum, so 35 % is a bed "
                 f"of packing fraction {solid / 0.35:.2f})", "", "", "", "", "", ""])
    return md(["bed at rest", "t [s]", "surface tilt, upper window [°]",
               "surface particles' centres above the drum's lowest point [mm]",
               "bed's top (+ r_p) [mm]", "cross-section below the centres [%]",
               "below the top [%]"], rows)


def settling_numbers(st, point):
    ts = timeseries(st, point)
    start = num(study(st)[point], "case.rotation_start")
    before = [r for r in ts if r["time"] <= start + 1e-9]
    peak = max(before, key=lambda r: r["kinetic_energy"])
    at = at_time(ts, start)
    last = [r["kinetic_energy"] for r in before if r["time"] > start - 0.1 - 1e-9]
    return dict(peak=peak, at=at,
                before_range=(min(last), max(last)),
                steady=num(study(st)[point], "means_over_window.kinetic_energy"),
                first_quiet=min((r["time"] for r in before
                                 if r["time"] > peak["time"] and r["kinetic_energy"] < 1e-7),
                                default=float("nan")))


def drum_grid(radius, length, rp, n, spacing):
    """The places of wetdem's start grid (src/wetdem/scene/setup.cpp, place_in_drum): a square
    grid of `spacing` diameters inside the drum, filled from the bottom row up, one bead above
    it offset along the axis. Returns (the beads' top row's height above the drum's centre,
    the offset bead's, axial layers) or None where the beads do not fit."""
    s = spacing * 2 * rp
    clearance = rp + 0.5 * (s - 2 * rp)
    nz = int(math.floor((length - 2 * clearance) / s)) + 1
    nxy = int(math.floor((radius - clearance) / s))
    rows = []
    for iy in range(-nxy, nxy + 1):
        count = sum(1 for ix in range(-nxy, nxy + 1)
                    if math.hypot(ix * s, iy * s) <= radius - clearance)
        rows.append((iy * s, count * nz))
    placed, top = 0, None
    for y, count in rows:
        if placed >= n - 1:
            break
        placed += count
        top = y
    if placed < n - 1:
        return None
    return top, top + s, nz


def case_value(st, point, key):
    m = re.search(rf"^{key} = (\S+)", read_text(point_file(st, point, "case.toml")), re.M)
    return float(m.group(1)) if m else float("nan")


@table("start_grid")
def t_start_grid():
    r = study("dry_speed")["rpm25"]
    radius, length = 0.5 * num(r, "case.drum_diameter"), num(r, "case.drum_length")
    rp, n = num(r, "case.particle_radius"), int(num(r, "case.particles"))
    g = 9.81
    a = at_time(table_file(point_file("dry_speed", "rpm25", "analysis", "angle_of_repose.csv")),
                num(r, "case.rotation_start"))
    settled = a["intercept"]  # the settled surface's centres at the drum's axis
    spacing = case_value("dry_speed", "rpm25", "grid_spacing")
    widest = spacing
    while drum_grid(radius, length, rp, n, round(widest + 0.01, 2)) is not None:
        widest = round(widest + 0.01, 2)
    rows = []
    for sp, label in ((spacing, "wetdem (`drum.grid_spacing`, every run here)"),
                      (widest, "the widest grid that holds the beads: the whole drum")):
        top, offset, nz = drum_grid(radius, length, rp, n, sp)
        fall = top - settled
        rows.append([label, f"{sp:g}", nz, f"{(radius + top) * 1e3:.1f}",
                     f"{fall * 1e3:.1f}", f"{math.sqrt(2 * max(fall, 0) / g):.3f}"])
    return md(["start grid", "spacing [bead diameters]", "axial layers",
               "top row above the drum's lowest point [mm]",
               "its fall to the settled surface [mm]", "free-fall time of that drop [s]"], rows)


@table("settling")
def t_settling():
    rows = []
    for st, point, label in (("dry_speed", "rpm25", "dry (the three speeds' runs are one run to 0.5 s)"),
                             ("capillary", "case4", "wet, case 4"),
                             ("capillary", "case7", "wet, case 7")):
        s = settling_numbers(st, point)
        at = s["at"]
        rows.append([label, sci(s["peak"]["kinetic_energy"]), f"{s['peak']['time']:.2f}",
                     f"{s['first_quiet']:.2f}", sci(at["kinetic_energy"]),
                     sci(at["rotational_energy"]),
                     f"{sci(s['before_range'][0])} – {sci(s['before_range'][1])}"])
    return md(["run", "largest kinetic energy while falling [J]", "at t [s]",
               "first below 10⁻⁷ J at t [s]", "translational at 0.5 s [J]",
               "rotational at 0.5 s [J]", "translational over 0.4–0.5 s [J]"], rows)


@table("settling_after")
def t_settling_after():
    rows = []
    for point in ("rpm5", "rpm25", "rpm45"):
        s = settling_numbers("dry_speed", point)
        r = study("dry_speed")[point]
        ts = timeseries("dry_speed", point)
        first = mean_in(ts, "kinetic_energy", 0.6, 1.0)
        rows.append([f"{num(r, 'case.drum_rpm'):g} RPM", sci(first), sci(s["steady"]),
                     f"{math.log10(s['steady'] / s['at']['kinetic_energy']):.1f}"])
    return md(["speed", "translational kinetic energy over 0.6–1 s [J]",
               "mean of the last 6 s [J]", "decades above the bed's at 0.5 s"], rows)


@table("settling_spread")
def t_settling_spread():
    """The translational kinetic energy at the drum's start over every run of the report: all
    start from the same grid (seed 1), so they differ only by what the study varies."""
    rows = []
    for name, _ in STUDY_LINES:
        vals, rot = [], []
        for point, r in study(name).items():
            ts = timeseries(name, point)
            if ts is None or r["status"] != "finished":
                continue
            at = at_time(ts, num(r, "case.rotation_start"))
            vals.append(at["kinetic_energy"])
            rot.append(at["kinetic_energy"] + at["rotational_energy"])
        if not vals:
            continue
        rows.append([name, len(vals), sci(min(vals)), sci(statistics.median(vals)), sci(max(vals)),
                     sci(statistics.median(rot))])
    return md(["study", "runs", "translational at 0.5 s, least [J]", "median [J]", "largest [J]",
               "translational + rotational, median [J]"], rows)


def transient(st, point):
    r = study(st)[point]
    rows = table_file(point_file(st, point, "analysis", "angle_of_repose.csv"))
    start = num(r, "case.rotation_start")
    rpm = num(r, "case.drum_rpm")
    mean, std = num(r, "angle_of_repose_mean"), num(r, "angle_of_repose_std")
    after = [x for x in rows if x["time"] >= start - 1e-9]
    # the rise: a line through the first 0.1 s of turning
    rise = [x for x in after if x["time"] <= start + 0.1 + 1e-9]
    rate = line_fit([x["time"] for x in rise], [x["angle_of_repose"] for x in rise])[0]
    # the first avalanche: the first fall of more than 2 stds (of the last 6 s) below the
    # highest angle so far; its peak is that highest angle
    best = after[0]
    peak = low = None
    for x in after:
        if x["angle_of_repose"] > best["angle_of_repose"]:
            best = x
        elif best["angle_of_repose"] - x["angle_of_repose"] > 2 * std:
            peak = best
            break
    if peak is not None:
        window = [x for x in after if peak["time"] < x["time"] <= peak["time"] + 0.3 + 1e-9]
        low = min(window, key=lambda x: x["angle_of_repose"])
    # settled: the first time after the low from which the mean over the next 0.5 s lies within
    # one std of the mean of the last 6 s
    settled = float("nan")
    if low is not None:
        for x in after:
            if x["time"] < low["time"]:
                continue
            nxt = [y["angle_of_repose"] for y in after if x["time"] <= y["time"] < x["time"] + 0.5]
            if abs(statistics.fmean(nxt) - mean) < std:
                settled = x["time"]
                break
    later = mean_in(after, "angle_of_repose", 1.5, 4.0)
    return dict(rpm=rpm, drum_rate=6.0 * rpm, rate=rate, peak=peak, low=low, settled=settled,
                mean=mean, std=std, start=start, later=later)


@table("angle_transient")
def t_angle_transient():
    rows = []
    for point in ("rpm5", "rpm25", "rpm45"):
        t = transient("dry_speed", point)
        p, lo = t["peak"], t["low"]
        rows.append([f"{t['rpm']:g} RPM", f"{t['drum_rate']:.0f}", f"{t['rate']:.0f}",
                     f"{p['angle_of_repose']:.1f} at {p['time']:.2f} s",
                     f"{lo['angle_of_repose']:.1f} at {lo['time']:.2f} s",
                     f"{t['settled'] - t['start']:.2f}", f"{t['later']:.2f}",
                     f"{t['mean']:.2f} ± {t['std']:.2f}"])
    return md(["speed", "the drum turns [°/s]", "the angle rises over the first 0.1 s [°/s]",
               "first avalanche: highest angle [°]", "lowest within 0.3 s after [°]",
               "settled after the start [s]", "mean over 1.5–4 s [°]", "mean ± std, last 6 s [°]"],
              rows)


# --- finding 3 ----------------------------------------------------------------------------------

@table("wall_friction")
def t_wall_friction():
    wf = study("wall_friction")
    mus = ["0.2", "0.3", "0.4", "0.8"]
    rows = []
    for rpm in ("5", "25", "45"):
        for col, std_col, label in (("angle_of_repose_mean", "angle_of_repose_std", "angle"),
                                    ("angle_of_repose_central_mean", "angle_of_repose_central_std",
                                     "central window†")):
            # the steps are those of the printed (rounded) angles, so that the row adds up
            vals = [round(num(wf[f"rpm{rpm}_mu{m}"], col), 2) for m in mus]
            stds = [num(wf[f"rpm{rpm}_mu{m}"], std_col) for m in mus]
            rows.append([f"{rpm} RPM, {label} [°] (std {min(stds):.2f}–{max(stds):.2f})"]
                        + [f"{v:.2f}" for v in vals]
                        + [signed(vals[1] - vals[0]), signed(vals[3] - vals[1])])
    return md(["μ_pw", "0.2", "0.3", "0.4", "0.8", "0.2 → 0.3", "0.3 → 0.8"], rows)


# --- finding 4 ----------------------------------------------------------------------------------

@table("time_step")
def t_time_step():
    ts = study("time_step")
    rows = []
    for point, r in ts.items():
        dt = num(r, "case.time_step")
        if math.isnan(dt):
            dt = float(point[2:])
        log = read_text(point_file("time_step", point, "wetdem.log"))
        m = re.search(r"= ([0-9.]+) t_c", log)
        ratio = m.group(1) if m else "–"
        if r["status"] == "finished":
            rows.append([f"{dt * 1e6:g}", ratio, f(num(r, "angle_of_repose_mean"), ".2f"),
                         f(num(r, "angle_of_repose_std"), ".2f"),
                         f(num(r, "angle_of_repose_central_mean"), ".2f"),
                         f(num(r, "angle_of_repose_central_std"), ".2f"), "finished"])
        else:
            why = read_text(point_file("time_step", point, "failed.txt"))
            speed = re.search(r"speed ([0-9.]+) m/s", why)
            at = re.search(r"at t = ([0-9.]+) s", why)
            rows.append([f"{dt * 1e6:g}", ratio, "–", "–", "–", "–",
                         f"blew up at t = {float(at.group(1)):.3f} s, a bead at "
                         f"{float(speed.group(1)):.0f} m/s (`failed.txt`)"])
    fin = [r for r in ts.values() if r["status"] == "finished"]
    means = [num(r, "angle_of_repose_mean") for r in fin]
    cmeans = [num(r, "angle_of_repose_central_mean") for r in fin]
    stds = [num(r, "angle_of_repose_std") for r in fin]
    rows.append(["spread", "", f"{max(means) - min(means):.2f}", f"{min(stds):.2f}–{max(stds):.2f}",
                 f"{max(cmeans) - min(cmeans):.2f}", "", ""])
    return md(["dt [µs]", "dt / t_c (`wetdem.log`)", "angle, upper window [°]", "std",
               "angle, central window† [°]", "std", "run"], rows)


@table("time_step_limit")
def t_time_step_limit():
    """scripts/time_step_limit.sh: each dt from the fill (0.5 s) and from a bed settled and
    flowing at 3 s (2 s more, wetdem run --from)."""
    p = path("time_step_limit", "runs.csv")
    with open(p, newline="") as fh:
        runs = list(csv.DictReader(fh))
    by = {}
    for r in runs:
        by.setdefault(r["dt_us"], {})[r["start"]] = r

    def cell(r):
        if r is None:
            return "not run yet"
        if r["ended"] == "refused at setup":
            return "refused at setup (dt ≥ t_c/2)"
        speed = float(r["max_speed_m_per_s"]) if r["max_speed_m_per_s"] else float("nan")
        if r["ended"] == "finished":
            return f"ran through, fastest bead {speed:.2f} m/s"
        blow = re.search(r"speed ([0-9.]+) m/s above .* at t = ([0-9.]+) s", r["reason"])
        if blow:
            return f"blew up at t = {float(blow.group(2)):.3f} s (a bead at {float(blow.group(1)):.0f} m/s)"
        return f"stopped at t = {float(r['t_end_s']):.3f} s: {r['reason']}"

    rows = []
    for dt in sorted(by, key=float):
        both = by[dt]
        ratio = next((r["dt_over_tc"] for r in both.values() if r["dt_over_tc"]), "")
        rows.append([dt, ratio or "–", cell(both.get("fill")), cell(both.get("settled"))])
    return md(["dt [µs]", "dt / t_c", "from the fill (0.5 s)",
               "from the settled, flowing bed (3–5 s)"], rows)


# --- finding 5 ----------------------------------------------------------------------------------

def angle_cells(r):
    return [f(num(r, "angle_of_repose_mean"), ".2f"), f(num(r, "angle_of_repose_std"), ".2f"),
            f(num(r, "angle_of_repose_central_mean"), ".2f"),
            f(num(r, "angle_of_repose_central_std"), ".2f")]


@table("beta_cd_altered")
def t_beta_cd_altered():
    lp = study("liquid_parameters")
    rows = []
    for cd in CDS:
        for beta in BETAS:
            rows.append([cd, beta] + angle_cells(lp[lp_point("altered", cd, beta)]))
    return md(["C_D", "β", "angle, upper window [°]", "std", "angle, central window† [°]", "std"],
              rows)


@table("beta_cd_rules")
def t_beta_cd_rules():
    lp = study("liquid_parameters")
    rows = []
    for cd in ("1", "0.5", "0"):
        for beta in ("0.2", "0.6", "2"):
            for rule in ("altered", "original"):
                r = lp[lp_point(rule, cd, beta)]
                rows.append([cd, beta, rule] + angle_cells(r)
                            + [thousands(num(r, "means_over_window.empty_contacts"))])
    return md(["C_D", "β", "rule", "angle, upper window [°]", "std", "angle, central window† [°]",
               "std", "empty contacts a frame"], rows)


@table("identical_runs")
def t_identical_runs():
    """The runs of the report that ended in the same time series, byte for byte: every point's
    timeseries.csv against every other's, and case7_long's first 10 s against the 10 s runs."""
    groups, order = {}, []
    for name, _ in STUDY_LINES:
        for point in study(name):
            p = point_file(name, point, "timeseries.csv.gz")
            if not os.path.exists(p):
                continue
            with gzip.open(p, "rt") as fh:
                text = fh.read()
            keys = [(text, f"`{name}/{point}`")]
            lines = text.splitlines(keepends=True)
            if name == "case7_long":  # its first 10 s, the rows to t = 10 s
                head = [ln for ln in lines[1:] if float(ln.split(",", 1)[0]) <= 10 + 1e-9]
                keys.append(("".join(lines[:1] + head), f"`{name}/{point}` to t = 10 s"))
            for key, label in keys:
                if key not in groups:
                    groups[key] = []
                    order.append(key)
                groups[key].append(label)
    rows = []
    for key in order:
        if len(groups[key]) > 1:
            rows.append([" = ".join(groups[key]), len(key.splitlines()) - 1])
    return md(["runs whose `timeseries.csv` are the same, byte for byte", "rows"], rows)


# --- finding 6 ----------------------------------------------------------------------------------

def fraction_text(x):
    if math.isnan(x):
        return "–"
    return f"{x:.3f}" if x == 0 or x >= 0.001 else f"{x:.1e}"


def pdf_row(point):
    r = study("liquid_parameters")[point]
    analysis = point_file("liquid_parameters", point, "analysis")
    lin = bridge_pdfs.read_table(os.path.join(analysis, "bridge_pdf.csv"))
    spikes = [bridge_pdfs.spike_ratio(lin, x) for x in (0.5, 0.25, 0.125)]
    tail = bridge_pdfs.exponential_tail(lin)
    return ([thousands(num(r, "bridges.bridges_in_pdf_per_frame")),
             fraction_text(num(r, "bridges.fraction_at_vmax")),
             f(num(r, "bridges.mean_volume_over_vmax"), ".3f"),
             f(num(r, "bridges.mean_volume") * 1e12, ".0f")]
            + ["–" if math.isnan(s) else f"{s:.2f}" for s in spikes]
            + ([f"{tail[0] * 1e12:.0f}", f"{tail[1]:.3f}"] if tail else ["–", "–"]))


PDF_HEADER = ["C_D", "β", "bridges per frame", "fraction at V_max", "mean V_b/V_max",
              "mean V_b [nl]", "spike at V_max/2", "at V_max/4", "at V_max/8",
              "decay volume V_e [nl]", "R² of the exponential"]


@table("bridge_pdfs_altered")
def t_bridge_pdfs_altered():
    return md(PDF_HEADER, [[cd, beta] + pdf_row(lp_point("altered", cd, beta))
                           for cd in CDS for beta in BETAS])


@table("bridge_pdfs_original")
def t_bridge_pdfs_original():
    return md(PDF_HEADER, [[cd, beta] + pdf_row(lp_point("original", cd, beta))
                           for cd in ("0.5", "1") for beta in ("0.2", "0.6", "2")])


def pdf_tail_numbers(point):
    r = study("liquid_parameters")[point]
    analysis = point_file("liquid_parameters", point, "analysis")
    lin = bridge_pdfs.read_table(os.path.join(analysis, "bridge_pdf.csv"))
    log = bridge_pdfs.read_table(os.path.join(analysis, "bridge_pdf_log.csv"))
    vmax = lin[-1]["volume_hi"]
    total = sum(b["count"] for b in lin)  # every bridge pooled, the empty-volume ones too
    in_log = sum(b["count"] for b in log)  # those of a volume a float32 frame holds (> 0)
    above_half = sum(b["count"] for b in lin if b["volume_lo"] >= 0.5 * vmax * (1 - 1e-6)) / total
    above_09 = sum(b["count"] for b in lin if b["volume_lo"] >= 0.9 * vmax * (1 - 1e-6)) / total
    below_1e6 = sum(b["count"] for b in log if b["volume_over_vmax"] < 1e-6) / in_log
    decades = sum(b["count"] for b in log if 1e-30 <= b["volume_over_vmax"] <= 1e-6) / total
    highest = max(b["density"] for b in lin[:-1])
    vmax_bin = lin[-1]["density"]
    # the tiny bridges: the slope of ln PDF against ln V over 1e-30 .. 1e-6 V_max
    tiny = [b for b in log if 1e-30 <= b["volume_over_vmax"] <= 1e-6 and b["density"] > 0]
    slope = line_fit([math.log(b["volume"]) for b in tiny],
                     [math.log(b["density"]) for b in tiny])[0] if len(tiny) >= 5 else float("nan")
    quarter = [b for b in lin if b["volume_lo"] <= 0.25 * vmax < b["volume_hi"]]
    return dict(total=total, above_half=above_half, above_09=above_09,
                zero=num(r, "bridges.zero_volume_fraction"), zeros=total - in_log,
                below_1e6=below_1e6, decades=decades,
                vmax_below_highest=highest / vmax_bin if vmax_bin > 0 else float("inf"),
                slope=slope, smallest=num(r, "bridges.min_volume"),
                quarter=quarter[0]["count"] if quarter else float("nan"))


def percent(x):
    if math.isnan(x):
        return "–"
    if x == 0:
        return "0"
    return f"{100 * x:.1f}" if x >= 0.01 else f"{100 * x:.2g}"


@table("bridge_pdf_tails")
def t_bridge_pdf_tails():
    rows = []
    for cd in ("0.5", "1"):
        for beta in ("0.2", "0.6", "2"):
            for rule in ("altered", "original"):
                n = pdf_tail_numbers(lp_point(rule, cd, beta))
                rows.append([cd, beta, rule, thousands(n["total"]), thousands(n["quarter"]),
                             percent(n["above_half"]), percent(n["above_09"]),
                             "–" if math.isinf(n["vmax_below_highest"]) else
                             f(n["vmax_below_highest"], ".0f" if n["vmax_below_highest"] >= 10
                               else ".2f"),
                             percent(n["below_1e6"]), percent(n["decades"]),
                             minus(f(n["slope"], ".2f")),
                             f"{percent(n['zero'])} ({n['zeros']:,.0f})",
                             "0" if n["smallest"] == 0 else f"{n['smallest'] * 1e12:.3f}"])
    return md(["C_D", "β", "rule", "bridges pooled (61 frames)", "of them in the V_max/4 bin",
               "above V_max/2 [%]", "above 0.9 V_max [%]", "highest bin over the V_max bin",
               "below 10⁻⁶ V_max [% of the log PDF]", "within 10⁻³⁰–10⁻⁶ V_max [% of all]",
               "slope of the log–log PDF there", "below 1.4·10⁻⁴⁵ m³ [%] (bridges)",
               "smallest bridge [nl]"], rows)


# --- finding 7 ----------------------------------------------------------------------------------

@table("wall_bridges")
def t_wall_bridges():
    wb = study("wall_bridges")
    rows = []
    for point, label in (("alpha0", "0"), ("alpha0.25", "0.25 (case 4, the default)"),
                         ("alpha0.5", "0.5"), ("alpha1", "1"), ("alpha1.5", "1.5"),
                         ("alpha2", "2"), ("none", "none (no wall bridges)")):
        r = wb[point]
        wbpf = num(r, "bridges.wall_bridges_per_frame")
        rows.append([label] + angle_cells(r)
                     + ["0" if wbpf == 0 else f"{wbpf:.1f}",
                        f(num(r, "means_over_window.wall_contacts"), ".1f"),
                        f(num(r, "maps.flow_speed_max"), ".3f")])
    return md(["α", "angle, upper window [°]", "std", "angle, central window† [°]", "std",
               "wall bridges per frame", "wall contacts per frame", "largest flow speed [m/s]"],
              rows)


# --- finding 8 ----------------------------------------------------------------------------------

STRETCH_BINS = 4  # as scripts/validation_figures.py


def steepest_stretch(u, v, bins=STRETCH_BINS):
    best = (-1.0, 0)
    for k in range(len(u) - bins + 1):
        slope = line_fit(u[k:k + bins], v[k:k + bins])[0]
        best = max(best, (math.degrees(math.atan(abs(slope))), k))
    return best


def surface(st, point):
    t = table_file(point_file(st, point, "analysis", "surface_profile.csv"))
    return ([x["u"] for x in t], [x["v"] for x in t], [x["fraction_from_upper"] for x in t])


def window_angle(u, v, frac, lo, hi):
    sel = [(a, b) for a, b, c in zip(u, v, frac) if lo - 1e-9 <= c <= hi + 1e-9]
    slope = line_fit([a for a, _ in sel], [b for _, b in sel])[0]
    return math.degrees(math.atan(abs(slope)))


@table("capillary_angles")
def t_capillary_angles():
    cap = study("capillary")
    rep = replicates(CAPILLARY_REPLICATES)
    header = ["point", "F_c [mN]", "Bo", "angle, upper window [°]", "std",
              "angle, central window† [°]", "std",
              "steepest stretch† of the mean surface [°]"]
    if rep:
        header += ["upper window, mean of the seeds ± s.e. (seeds)",
                   "central window†, mean of the seeds ± s.e. (seeds)"]
    rows = []
    for point, label in CAPILLARY_LABEL.items():
        r = cap[point]
        fc, bo = num(r, "capillary_force_max") * 1e3, num(r, "bond")
        u, v, _ = surface("capillary", point)
        row = [label, "0" if fc == 0 else f"{fc:.3f}", "0" if bo == 0 else f"{bo:.2f}"] \
            + angle_cells(r) + [f"{steepest_stretch(u, v)[0]:.1f}"]
        if rep:
            row += [pm_se(rep.get(point), "angle_of_repose_mean"),
                    pm_se(rep.get(point), "angle_of_repose_central_mean")]
        rows.append(row)
    return md(header, rows)


def acf(xs, lag):
    m = statistics.fmean(xs)
    d = [x - m for x in xs]
    den = sum(x * x for x in d)
    return sum(d[i] * d[i + lag] for i in range(len(d) - lag)) / den


@table("capillary_surface")
def t_capillary_surface():
    cap = study("capillary")
    rows = []
    for point, label in CAPILLARY_LABEL.items():
        u, v, frac = surface("capillary", point)
        extent = abs(u[0] - u[-1])
        # the slopes between the upper window's first three bins (12.5-22.5 % from the top)
        top = []
        for k in range(len(u) - 1):
            if 0.1 - 1e-9 <= frac[k] <= 0.2 + 1e-9:
                top.append(math.degrees(math.atan((v[k] - v[k + 1]) / (u[k] - u[k + 1]))))
        moved = window_angle(u, v, frac, 0.3, 0.7)
        a = [x for x in table_file(point_file("capillary", point, "analysis", "angle_of_repose.csv"))
             if x["in_mean_window"] == 1]
        angles = sorted(x["angle_of_repose"] for x in a)
        p5 = angles[int(0.05 * (len(angles) - 1))]
        p95 = angles[int(round(0.95 * (len(angles) - 1)))]
        series = [x["angle_of_repose"] for x in a]
        dt = a[1]["time"] - a[0]["time"]
        first_zero = next((k for k in range(1, len(series) // 2) if acf(series, k) <= 0), None)
        if first_zero is None:
            best = (float("nan"), float("nan"))
        else:
            span = int(round(2.0 / dt))
            best = max((acf(series, k), k) for k in range(first_zero, first_zero + span + 1))
        rows.append([label, f"{extent * 1e3:.0f}",
                     "–" if not top else minus(f"{min(top):.0f}") + " to " + minus(f"{max(top):.0f}"), f"{moved:.1f}",
                     minus(f"{p5:.1f}"), f"{p95:.1f}", f"{best[0]:.2f}", f"{best[1] * dt:.2f}"])
    return md(["point", "the mean surface's extent (outermost bins' u) [mm]",
               "slopes between the upper window's first three bins [°]",
               "angle over 30–70 %† of the mean surface [°]",
               "upper-window angle, 5th percentile [°]", "95th percentile [°]",
               "largest autocorrelation within 2 s beyond its first zero", "at lag [s]"], rows)


# --- finding 9 ----------------------------------------------------------------------------------

def shells(st, point):
    return table_file(point_file(st, point, "analysis", "liquid_shells.csv"))


@table("liquid_core")
def t_liquid_core():
    cap = study("capillary")
    maps = {"case2": "[maps.png](validation/capillary/figures/maps.png), 3rd row", "case7": "same"}
    rows = []
    for point, label in CAPILLARY_LABEL.items():
        r = cap[point]
        end = shells("capillary", point)[-1]
        rows.append([label, f(num(r, "migration.core_liquid"), ".3f"), f(end["shell_1"], ".3f"),
                     f(num(r, "migration.outer_liquid"), ".3f"), f(end["shell_5"], ".3f"),
                     maps.get(point, "–")])
    r = study("case7_long")["case7_100s"]
    end = shells("case7_long", "case7_100s")[-1]
    rows.append(["case 7 for 100 s (`case7_long`)", f(num(r, "migration.core_liquid"), ".3f"),
                 f(end["shell_1"], ".3f"), f(num(r, "migration.outer_liquid"), ".3f"),
                 f(end["shell_5"], ".3f"),
                 "[maps.png](validation/case7_long/figures/maps.png), 1st row"])
    return md(["point", "core, mean of the last 6 s", "core at the run's end",
               "outer fifth, last 6 s", "outer fifth at the run's end", "liquid maps"], rows)


LONG_STRETCHES = [(4, 10), (10, 20), (20, 40), (40, 60), (60, 80), (80, 100)]


@table("case7_long_stretches")
def t_case7_long_stretches():
    s = shells("case7_long", "case7_100s")
    core = [f"{mean_in(s, 'shell_1', lo, hi, lo_open=True):.3f}" for lo, hi in LONG_STRETCHES]
    outer = [f"{mean_in(s, 'shell_5', lo, hi, lo_open=True):.3f}" for lo, hi in LONG_STRETCHES]
    late = [x for x in s if x["time"] >= 50 - 1e-9]
    slope = line_fit([x["time"] for x in late], [x["shell_1"] for x in late])[0]
    return md(["time [s]"] + [f"{lo}–{hi}" for lo, hi in LONG_STRETCHES]
              + ["a line over 50–100 s, per 10 s"],
              [["core"] + core + [signed(10 * slope, ".4f")],
               ["outer fifth"] + outer + [""]])


@table("case7_10s_100s")
def t_case7_10s_100s():
    c7, lg = study("capillary")["case7"], study("case7_long")["case7_100s"]
    rows = []
    for label, r in (("case 7, 10 s (capillary)", c7), ("case 7, 100 s (case7_long)", lg)):
        w = f"{num(r, 'time_last') - 6:g}–{num(r, 'time_last'):g}"
        rows.append([label, w,
                     f"{num(r, 'angle_of_repose_mean'):.2f} ± {num(r, 'angle_of_repose_std'):.2f}",
                     f"{num(r, 'angle_of_repose_central_mean'):.2f} ± "
                     f"{num(r, 'angle_of_repose_central_std'):.2f}",
                     thousands(num(r, "bridges.bridges_in_pdf_per_frame")),
                     f"{num(r, 'migration.rupture_distance'):.3f}",
                     f"{num(r, 'migration.core_liquid'):.3f}"])
    return md(["run", "window [s]", "angle, upper window [°]", "central window† [°]",
               "pair bridges with liquid a frame", "ruptures' mean distance from the centre / rms radius",
               "core liquid"], rows)


# --- finding 10 ---------------------------------------------------------------------------------

@table("migration")
def t_migration():
    cap = study("capillary")
    rows = []
    for point, label in CAPILLARY_LABEL.items():
        r = cap[point]
        rows.append([label, f(num(r, "migration.liquid_at_highest_strain_rate"), ".3f"),
                     f(num(r, "migration.strain_rate_distance"), ".3f"),
                     sci(num(r, "migration.temperature_lower_half")),
                     f(num(r, "migration.flowing_layer_depth") * 1e3, ".1f"),
                     f(num(r, "maps.flow_speed_max"), ".3f")])
    return md(["point", "liquid where the strain rate is highest (top tenth) / mean",
               "strain-rate distance from the centre / bed rms radius",
               "granular temperature, lower half [m²/s²]", "flowing layer depth [mm]",
               "largest flow speed [m/s]"], rows)


@table("ruptures_committed")
def t_ruptures_committed():
    """The cells of the rupture census that committed files hold: the frame comparison's
    measures of the capillary study (its runs compare frames), and case 7's counted rate from
    case7_long, whose first 10 s are case 7's run (identical_runs)."""
    cap = study("capillary")
    s = shells("case7_long", "case7_100s")
    frames = [x for x in s if 4 - 1e-9 <= x["time"] <= 10 + 1e-9]
    counted_rate = statistics.fmean(x["ruptures"] for x in frames) / 0.01
    rows = [["ruptures per second", thousands(num(cap["case2"], "migration.ruptures_per_second")),
             thousands(num(cap["case7"], "migration.ruptures_per_second")),
             thousands(counted_rate)]]
    for col, spec in (("migration.rupture_map_distance", ".3f"),
                      ("migration.liquid_rupture_correlation", "+.3f"),
                      ("migration.liquid_at_highest_rupture_rate", ".3f")):
        rows.append([f"`{col.split('.', 1)[1]}`",
                     minus(f(num(cap["case2"], col), spec)), minus(f(num(cap["case7"], col), spec)),
                     "–"])
    return md(["", "case 2, seen in frames (`capillary`)", "case 7, seen in frames (`capillary`)",
               "case 7, counted (`case7_long`, its frames of 4–10 s)"], rows)


def counted(st, point):
    return "counted by the engine" in header_comment(
        point_file(st, point, "analysis", "liquid_shells.csv"))


@table("startup_ruptures")
def t_startup_ruptures():
    rows = []
    cands = [("case7_long", "case7_100s", "case 7 (`case7_long`)"),
             ("wall_bridges", "none", "case 4 without wall bridges (C_D = 0.5, β = 0.6)"),
             ("liquid_parameters", lp_point("altered", "0.5", "2"), "C_D = 0.5, β = 2"),
             ("liquid_parameters", lp_point("altered", "0", "0.2"), "C_D = 0, β = 0.2"),
             ("wall_bridges", "alpha2", "case 4, α = 2")]
    for st, point, label in cands:
        if not counted(st, point):
            continue
        s = shells(st, point)
        start = [x for x in s if 0.5 < x["time"] <= 2.0 + 1e-9]
        peak = max(start, key=lambda x: x["ruptures"])
        steady = [x for x in s if 4 < x["time"] <= 10 + 1e-9]
        rate = statistics.fmean(x["ruptures"] for x in steady)
        per_peak = peak["released_liquid"] / peak["ruptures"] if peak["ruptures"] else float("nan")
        per_steady = (sum(x["released_liquid"] for x in steady)
                      / sum(x["ruptures"] for x in steady))
        calm = max(x["time"] for x in start if x["ruptures"] > 3 * rate) \
            if any(x["ruptures"] > 3 * rate for x in start) else float("nan")
        rows.append([label, f"`{point}`", thousands(peak["ruptures"]), f"{peak['time']:.2f}",
                     f"{per_peak * 1e12:.2g}", thousands(rate), f"{per_steady * 1e12:.0f}",
                     f(calm, ".2f")])
    return md(["run", "point", "most ruptures in one 0.01 s over 0.5–2 s", "at t [s]",
               "liquid each released then [nl]", "ruptures per 0.01 s over 4–10 s",
               "liquid each released over 4–10 s [nl]",
               "last frame before 2 s above 3× the steady count [s]"], rows)


# --- Table 3 ------------------------------------------------------------------------------------

@table("table3")
def t_table3():
    return table3.comparison_table(path("capillary"))


@table("table3_reconstruction")
def t_table3_reconstruction():
    return table3.reconstruction_table() + "\n\n" + table3.reconstruction_summary()


# ----------------------------------------------------------------------------------------------

def generate(name):
    return TABLES[name]().rstrip("\n")


def check_or_write(doc, write):
    text = read_text(doc)
    seen, failures = [], []

    def replace(m):
        indent, name = m.group(1), m.group(2)
        old = "\n".join(line[len(indent):] if line.startswith(indent) else line
                        for line in m.group(3).rstrip("\n").split("\n"))
        seen.append(name)
        if name not in TABLES:
            failures.append(f"{doc}: the marker names table '{name}', which {GENERATOR} does "
                            f"not make (--list)")
            return m.group(0)
        new = generate(name)
        if new != old:
            if write:
                print(f"{doc}: table '{name}' rewritten")
            else:
                diff = "\n".join(difflib.unified_diff(
                    old.splitlines(), new.splitlines(), f"{doc}: table {name}",
                    f"{GENERATOR} {name}", lineterm="", n=0))
                failures.append(f"table '{name}' differs from the data:\n{diff}")
        body = "\n".join(indent + line if line else line for line in new.split("\n"))
        return f"{indent}<!-- table: {name} ({GENERATOR}) -->\n{body}\n{indent}<!-- end table -->"

    out = MARK.sub(replace, text)
    for name in TABLES:
        if name not in seen:
            failures.append(f"{doc}: no marker for table '{name}' "
                            f"(<!-- table: {name} ({GENERATOR}) --> ... <!-- end table -->)")
    for name in set(seen):
        if seen.count(name) > 1:
            failures.append(f"{doc}: table '{name}' is marked {seen.count(name)} times")
    if write:
        if out != text:
            with open(doc, "w") as fh:
                fh.write(out)
        for msg in failures:
            if "differs" not in msg:
                print(msg, file=sys.stderr)
        return 1 if any("differs" not in m for m in failures) else 0
    for msg in failures:
        print(msg, file=sys.stderr)
    if not failures:
        print(f"{doc}: all {len(seen)} tables match the data under {DATA}")
    return 1 if failures else 0


def main():
    global DATA
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="*")
    ap.add_argument("--check", metavar="REPORT")
    ap.add_argument("--write", metavar="REPORT")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--data", help="the validation data (default: validation/ beside the report)")
    a = ap.parse_args()
    doc = a.check or a.write
    if a.data:
        DATA = a.data
    elif doc:
        DATA = os.path.join(os.path.dirname(os.path.abspath(doc)), "validation")
    else:
        DATA = os.path.join(HERE, "..", "docs", "validation")
    if a.list:
        print("\n".join(TABLES))
        return 0
    if doc:
        return check_or_write(doc, write=bool(a.write))
    for name in a.names or TABLES:
        if name not in TABLES:
            sys.exit(f"no table '{name}' (--list)")
        print(f"<!-- table: {name} ({GENERATOR}) -->\n{generate(name)}\n<!-- end table -->\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
