"""Study `sizing`: the smallest diameter that meets the descent box (paper section III.C, Fig. 5).

* `robotic` (6 t, 6 km/s): the supersonic parachute box, Mach 1.1-2.2 with q 239-850 Pa at
  or above 10 km (summary key `parachute_box.met`); the paper sizes it at 7 m.
* `human-cargo` (50 t, 6 km/s): the SRP box, Mach below 3.5 at or above 3 km (`srp_box.met`);
  the paper sizes it at 16 m.

Every vehicle is fully rigid, as in the paper's Fig. 5 (`vehicle.ribs.flexible=false`; the
12-rib faceted skirt keeps its shape). The diameter is searched on a grid of 0.1 m inside a
bracket (robotic 5-12 m, human-cargo 8-24 m; reduced: 6-10 and 10-18 m on a 0.5 m grid). Both
ends are run first; if the box is met at the lower end or missed at the upper end the study
says so and stops there. Otherwise the bracket is narrowed by bisection (with more workers
than searches, each round evaluates several evenly spaced interior points, a k-section) until
the smallest grid diameter that meets the box and the largest that does not are neighbours.
The result is a grid point, so it is the same for any `--jobs` as long as "met" is monotonic
in the diameter; the list of diameters evaluated on the way (``sizing_evaluations.csv``) does
depend on `--jobs`.

The paper does not give its entry flight path angle; the missions use -12.7 deg (the value that
reproduces Table 4's peak g at 16 m). The paper's two diameters are also flown at entry FPAs of
-11 to -15 deg (`sizing_fpa_sensitivity`), to show how much of the sizing difference an FPA
could explain.

A skirt shorter than the 1.1 m strut distance (D < 6.57 m) would be rejected by the config; as
the ribs are rigid here the strut position has no effect, and it is put at mid-rib there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from entry_sim import missions
from entry_sim.studies.common import (
    Case,
    CaseResult,
    CaseRunner,
    Check,
    Column,
    StudyOptions,
    StudyResult,
    Table,
    new_figure,
    save_figure,
)


@dataclass(frozen=True)
class SizingTarget:
    """One sizing search.

    Attributes:
        mission: built-in mission.
        box: summary key of the box (`parachute_box` or `srp_box`).
        bracket_m: (smallest, largest) diameter searched (m).
        paper_diameter_m: the paper's answer (m).
        reduced_stop_altitude_m: stop altitude of the reduced variant (just below the box).
        reduced_bracket_m: the narrower bracket of the reduced variant (m).
    """

    mission: str
    box: str
    bracket_m: tuple[float, float]
    paper_diameter_m: float
    reduced_stop_altitude_m: float
    reduced_bracket_m: tuple[float, float]

    def bracket(self, reduced: bool) -> tuple[float, float]:
        """The bracket searched (m)."""
        return self.reduced_bracket_m if reduced else self.bracket_m


TARGETS: tuple[SizingTarget, ...] = (
    SizingTarget("robotic", "parachute_box", (5.0, 12.0), 7.0, 9000.0, (6.0, 10.0)),
    SizingTarget("human-cargo", "srp_box", (8.0, 24.0), 16.0, 2500.0, (10.0, 18.0)),
)

GRID_STEP_M = 0.1
FPA_SENSITIVITY_DEG: tuple[float, ...] = (-11.0, -12.0, -12.7, -14.0, -15.0)
"""Entry flight path angles flown at the paper's diameters (the paper does not give its FPA)."""
REDUCED_FPA_SENSITIVITY_DEG: tuple[float, ...] = (-12.0, -14.0)
REDUCED_GRID_STEP_M = 0.5
REDUCED_OVERRIDES: tuple[str, ...] = ("simulation.dt_s=0.25", "vehicle.ribs.elements=3")
COLUMNS: tuple[str, ...] = (
    "time_s",
    "altitude_m",
    "velocity_mps",
    "mach",
    "dynamic_pressure_pa",
    "g_load",
    "heat_flux_w_cm2",
)


@dataclass
class Search:
    """The state of one target's grid search (indices into its grid)."""

    target: SizingTarget
    grid_m: list[float]
    lo: int | None = None
    hi: int | None = None
    status: str = "searching"

    @property
    def active(self) -> bool:
        """Still narrowing the bracket."""
        return (
            self.status == "searching"
            and self.lo is not None
            and self.hi is not None
            and self.hi - self.lo > 1
        )


def grid_of(bracket_m: tuple[float, float], step_m: float) -> list[float]:
    """Diameters lo, lo + step, ..., hi (rounded to 1e-9 m so they print as decimals)."""
    n = round((bracket_m[1] - bracket_m[0]) / step_m)
    return [round(bracket_m[0] + i * step_m, 9) for i in range(n + 1)]


def interior_points(lo: int, hi: int, count: int) -> list[int]:
    """`count` (at most hi - lo - 1) evenly spaced grid indices strictly between lo and hi."""
    count = max(1, min(count, hi - lo - 1))
    points = sorted({lo + round(k * (hi - lo) / (count + 1)) for k in range(1, count + 1)})
    return [p for p in points if lo < p < hi]


def diameter_overrides(target: SizingTarget, diameter_m: float, reduced: bool) -> tuple[str, ...]:
    """The `--set` overrides of one rigid vehicle of diameter D."""
    v = missions.get(target.mission).vehicle
    rib_length = (diameter_m - v.rigid_diameter_m) / 2.0 / math.sin(math.radians(v.cone_half_angle_deg))
    out = ["vehicle.ribs.flexible=false", f"vehicle.diameter_m={diameter_m!r}"]
    if rib_length <= v.ribs.strut_distance_m:
        out.append(f"vehicle.ribs.strut_distance_m={0.5 * rib_length!r}")
    if reduced:
        out += [*REDUCED_OVERRIDES, f"simulation.stop_altitude_m={target.reduced_stop_altitude_m!r}"]
    return tuple(out)


def _met(result: CaseResult, box: str) -> bool:
    return bool(result.summary[box]["met"])


def search(
    runner: CaseRunner, options: StudyOptions
) -> tuple[list[Search], dict[tuple[str, int], CaseResult]]:
    """Run every target's search; returns the searches and all evaluated runs by (mission, index)."""
    step = REDUCED_GRID_STEP_M if options.reduced else GRID_STEP_M
    searches = [Search(t, grid_of(t.bracket(options.reduced), step)) for t in TARGETS]
    done: dict[tuple[str, int], CaseResult] = {}

    def evaluate(points: list[tuple[Search, int]], desc: str) -> None:
        todo = [(s, i) for s, i in points if (s.target.mission, i) not in done]
        cases = [
            Case(
                f"{s.target.mission} D {s.grid_m[i]:g} m",
                s.target.mission,
                diameter_overrides(s.target, s.grid_m[i], options.reduced),
                mode=options.mode,
                columns=COLUMNS,
            )
            for s, i in todo
        ]
        for (s, i), result in zip(todo, runner.run(cases, desc=desc), strict=True):
            done[(s.target.mission, i)] = result

    evaluate([(s, i) for s in searches for i in (0, len(s.grid_m) - 1)], "sizing: bracket ends")
    for s in searches:
        key = s.target.mission
        if _met(done[(key, 0)], s.target.box):
            s.status, s.hi = "met at every diameter of the bracket (at its lower end already)", 0
        elif not _met(done[(key, len(s.grid_m) - 1)], s.target.box):
            s.status, s.lo = "never met in the bracket (not even at its upper end)", len(s.grid_m) - 1
        else:
            s.lo, s.hi = 0, len(s.grid_m) - 1
    round_no = 0
    while any(s.active for s in searches):
        round_no += 1
        active = [s for s in searches if s.active]
        per = max(1, options.jobs // len(active))
        points = []
        for s in active:
            assert s.lo is not None and s.hi is not None
            points += [(s, i) for i in interior_points(s.lo, s.hi, per)]
        evaluate(points, f"sizing: round {round_no}")
        for s in active:
            assert s.lo is not None and s.hi is not None
            tried = sorted(i for (m, i) in done if m == s.target.mission and s.lo < i < s.hi)
            for i in tried:
                if _met(done[(s.target.mission, i)], s.target.box):
                    s.hi = i
                    break
                s.lo = i
    for s in searches:
        if s.status == "searching":
            s.status = "bisection"
    return searches, done


def _at_limit(result: CaseResult, box: str) -> dict[str, Any] | None:
    at: dict[str, Any] | None = result.summary[box]["at_mach_max"]
    return at


def tables(
    searches: list[Search], done: dict[tuple[str, int], CaseResult], step_m: float
) -> tuple[Table, Table]:
    """The sizing result per mission, and every diameter evaluated."""
    result = Table(
        "sizing",
        "Fig. 5 sizing: smallest rigid diameter that meets the descent box",
        [
            Column("mission", "mission"),
            Column("box", "box"),
            Column("bracket", "bracket [m]"),
            Column("grid_step_m", "grid [m]", "{:g}"),
            Column("status", "result"),
            Column("sized_diameter_m", "smallest D meeting the box [m]", "{:.1f}"),
            Column("largest_failing_diameter_m", "largest D missing it [m]", "{:.1f}"),
            Column("paper_diameter_m", "paper [m]", "{:g}"),
            Column("difference_m", "difference [m]", "{:+.1f}"),
            Column("altitude_at_mach_limit_m", "altitude at box Mach limit [m]", "{:.0f}"),
            Column("q_at_mach_limit_pa", "q at box Mach limit [Pa]", "{:.0f}"),
            Column("ballistic_coefficient_kg_m2", "BC at entry [kg/m^2]", "{:.1f}"),
        ],
    )
    evals = Table(
        "sizing_evaluations",
        "Every diameter evaluated by the search (depends on --jobs)",
        [
            Column("mission", "mission"),
            Column("diameter_m", "D [m]", "{:.1f}"),
            Column("met", "box met"),
            Column("altitude_at_mach_limit_m", "altitude at Mach limit [m]", "{:.0f}"),
            Column("q_at_mach_limit_pa", "q at Mach limit [Pa]", "{:.0f}"),
        ],
    )
    for s in searches:
        t = s.target
        sized = s.grid_m[s.hi] if s.hi is not None else None
        failing = s.grid_m[s.lo] if s.lo is not None else None
        at = _at_limit(done[(t.mission, s.hi)], t.box) if s.hi is not None else None
        bc = done[(t.mission, s.hi)].summary["ballistic_coefficient_kg_m2"] if s.hi is not None else None
        result.rows.append(
            {
                "mission": t.mission,
                "box": t.box,
                "bracket": f"{s.grid_m[0]:g}-{s.grid_m[-1]:g}",
                "grid_step_m": step_m,
                "status": s.status,
                "sized_diameter_m": sized,
                "largest_failing_diameter_m": failing,
                "paper_diameter_m": t.paper_diameter_m,
                "difference_m": sized - t.paper_diameter_m
                if sized is not None and s.status == "bisection"
                else None,
                "altitude_at_mach_limit_m": at["altitude_m"] if at else None,
                "q_at_mach_limit_pa": at["dynamic_pressure_pa"] if at else None,
                "ballistic_coefficient_kg_m2": bc,
            }
        )
        for i in sorted(i for (m, i) in done if m == t.mission):
            r = done[(t.mission, i)]
            at = _at_limit(r, t.box)
            evals.rows.append(
                {
                    "mission": t.mission,
                    "diameter_m": s.grid_m[i],
                    "met": _met(r, t.box),
                    "altitude_at_mach_limit_m": at["altitude_m"] if at else None,
                    "q_at_mach_limit_pa": at["dynamic_pressure_pa"] if at else None,
                }
            )
    return result, evals


def paper_case(target: SizingTarget, options: StudyOptions, fpa_deg: float | None = None) -> Case:
    """The rigid vehicle of the paper's diameter; at entry FPA `fpa_deg` if given (else the mission's)."""
    overrides = diameter_overrides(target, target.paper_diameter_m, options.reduced)
    label = f"{target.mission} D {target.paper_diameter_m:g} m"
    if fpa_deg is None:
        label += " (paper)"
    else:
        overrides = (*overrides, f"entry.flight_path_angle_deg={fpa_deg!r}")
        label += f", FPA {fpa_deg:g} deg"
    return Case(label, target.mission, overrides, mode=options.mode, columns=COLUMNS)


def fpa_sensitivity_table(fpas: tuple[float, ...], runs: list[CaseResult]) -> Table:
    """The paper's diameter of each target flown at several entry flight path angles."""
    table = Table(
        "sizing_fpa_sensitivity",
        "The paper's diameters vs entry flight path angle (rigid; the paper does not give its FPA)",
        [
            Column("mission", "mission"),
            Column("diameter_m", "D [m]", "{:g}"),
            Column("flight_path_angle_deg", "entry FPA [deg]", "{:g}"),
            Column("stop_reason", "run ended"),
            Column("met", "box met"),
            Column("altitude_at_mach_limit_m", "altitude at box Mach limit [m]", "{:.0f}"),
            Column("q_at_mach_limit_pa", "q at box Mach limit [Pa]", "{:.0f}"),
            Column("peak_g", "peak g", "{:.2f}"),
        ],
    )
    pairs = [(t, fpa) for t in TARGETS for fpa in fpas]
    for (t, fpa), r in zip(pairs, runs, strict=True):
        at = _at_limit(r, t.box)
        table.rows.append(
            {
                "mission": t.mission,
                "diameter_m": t.paper_diameter_m,
                "flight_path_angle_deg": fpa,
                "stop_reason": r.summary["final"]["stop_reason"],
                "met": _met(r, t.box),
                "altitude_at_mach_limit_m": at["altitude_m"] if at else None,
                "q_at_mach_limit_pa": at["dynamic_pressure_pa"] if at else None,
                "peak_g": r.summary["peak_g_load"],
            }
        )
    return table


def _draw(ax: Any, ax2: Any, ax3: Any, r: CaseResult, label: str, style: str) -> None:
    ax.plot(r["velocity_mps"], r["altitude_m"] / 1e3, style, lw=1.2, label=label)
    ax2.plot(r["mach"], r["altitude_m"] / 1e3, style, lw=1.2, label=label)
    if ax3 is not None:
        ax3.plot(r["mach"], r["dynamic_pressure_pa"], style, lw=1.2, label=label)


def figure(search_: Search, runs: list[tuple[str, CaseResult]], out_dir: Path) -> Path:
    """Velocity-altitude and Mach-altitude (and q-Mach for the parachute) with the box drawn."""
    from matplotlib.patches import Rectangle

    t = search_.target
    chute = t.box == "parachute_box"
    fig, axes = new_figure(3 if chute else 2, width_in=5.0)
    ax, ax2 = axes[0], axes[1]
    ax3 = axes[2] if chute else None
    for (label, r), style in zip(runs, ("b-", "r--", "g:"), strict=False):
        _draw(ax, ax2, ax3, r, label, style)
    box = runs[0][1].summary[t.box]["box"]
    if chute:
        ax2.add_patch(
            Rectangle(
                (box["mach_min"], box["altitude_min_m"] / 1e3),
                box["mach_max"] - box["mach_min"],
                30.0,
                fill=False,
                ec="k",
                lw=1.5,
                label="parachute box (Mach, altitude)",
            )
        )
        assert ax3 is not None
        ax3.add_patch(
            Rectangle(
                (box["mach_min"], box["dynamic_pressure_min_pa"]),
                box["mach_max"] - box["mach_min"],
                box["dynamic_pressure_max_pa"] - box["dynamic_pressure_min_pa"],
                fill=False,
                ec="k",
                lw=1.5,
                label="parachute box (Mach, q)",
            )
        )
        ax3.set_xlim(0.5, 5.0)
        ax3.set_ylim(0, 3000)
        ax3.set_xlabel("Mach")
        ax3.set_ylabel("dynamic pressure [Pa]")
        ax3.set_title("q-Mach (box above 10 km)")
        ax3.grid(True, alpha=0.3)
        ax3.legend(fontsize=7)
    else:
        ax2.add_patch(
            Rectangle(
                (0.0, box["altitude_min_m"] / 1e3),
                box["mach_max"],
                30.0,
                fill=False,
                ec="k",
                lw=1.5,
                label="SRP box",
            )
        )
    ax.set_xlabel("velocity [m/s]")
    ax.set_ylabel("altitude [km]")
    ax.set_ylim(0, 70)
    ax.set_title(f"Fig. 5: {t.mission}, velocity-altitude")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    ax2.set_xlim(0, 8)
    ax2.set_ylim(0, 40)
    ax2.set_xlabel("Mach")
    ax2.set_ylabel("altitude [km]")
    ax2.set_title("Mach-altitude")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7)
    return save_figure(fig, out_dir / f"fig5_sizing_{t.mission}.png")


def run(options: StudyOptions) -> StudyResult:
    """Run the sizing study (see the module docstring)."""
    step = REDUCED_GRID_STEP_M if options.reduced else GRID_STEP_M
    with CaseRunner(options) as runner:
        searches, done = search(runner, options)
        # the paper's diameters (for the figures and the notes) and their FPA sensitivity, in one
        # batch; the sensitivity row at the mission's own FPA is the paper run itself
        fpas = REDUCED_FPA_SENSITIVITY_DEG if options.reduced else FPA_SENSITIVITY_DEG
        own = {t.mission: missions.get(t.mission).entry.flight_path_angle_deg for t in TARGETS}
        extra = [(t, fpa) for t in TARGETS for fpa in fpas if fpa != own[t.mission]]
        batch = runner.run(
            [paper_case(t, options) for t in TARGETS] + [paper_case(t, options, fpa) for t, fpa in extra],
            desc="sizing: paper diameters and FPA sensitivity",
        )
        paper_runs = batch[: len(TARGETS)]
        extra_runs = dict(zip(((t.mission, fpa) for t, fpa in extra), batch[len(TARGETS) :], strict=True))
        fpa_runs = [
            paper_run if fpa == own[t.mission] else extra_runs[(t.mission, fpa)]
            for t, paper_run in zip(TARGETS, paper_runs, strict=True)
            for fpa in fpas
        ]
        wall = dict(runner.wall_time_s)
    result, evals = tables(searches, done, step)
    fpa_table = fpa_sensitivity_table(fpas, fpa_runs)
    checks, notes, figures, cases = [], [], [], []
    for s, row, paper_run in zip(searches, result.rows, paper_runs, strict=True):
        t = s.target
        ok = s.status == "bisection" and abs(float(row["sized_diameter_m"]) - t.paper_diameter_m) <= 1.0
        checks.append(
            Check(
                f"{t.mission}: sized diameter within 1 m of the paper's {t.paper_diameter_m:g} m",
                ok,
                f"{s.status}; smallest D meeting the {t.box}: {row['sized_diameter_m']} m, "
                "largest missing it: "
                f"{row['largest_failing_diameter_m']} m",
            )
        )
        at = _at_limit(paper_run, t.box)
        where = (
            f"Mach {at['mach']:g} at {at['altitude_m'] / 1e3:.2f} km "
            f"with q {at['dynamic_pressure_pa']:.0f} Pa"
            if at
            else "the box Mach limit is never reached"
        )
        notes.append(
            f"{t.mission} at the paper's {t.paper_diameter_m:g} m: {t.box} "
            f"{'met' if _met(paper_run, t.box) else 'NOT met'}; {where}."
        )
        runs = []
        if s.hi is not None:
            runs.append((f"D {s.grid_m[s.hi]:g} m (smallest meeting)", done[(t.mission, s.hi)]))
        if s.lo is not None:
            runs.append((f"D {s.grid_m[s.lo]:g} m (largest missing)", done[(t.mission, s.lo)]))
        runs.append((f"D {t.paper_diameter_m:g} m (paper)", paper_run))
        figures.append(figure(s, runs, options.out_dir))
        cases += [done[(t.mission, i)] for i in sorted(i for (m, i) in done if m == t.mission)]
        cases.append(paper_run)
        rows = [r for r in fpa_table.rows if r["mission"] == t.mission]
        meeting = [r for r in rows if r["met"]]
        notes.append(
            f"{t.mission} at {t.paper_diameter_m:g} m over entry FPA "
            + ", ".join(f"{float(r['flight_path_angle_deg']):g}" for r in rows)
            + " deg: the box is met at "
            + (", ".join(f"{float(r['flight_path_angle_deg']):g} deg (peak g {float(r['peak_g']):.1f})"
                         for r in meeting) if meeting else "none of them")
            + f"; the missions fly {missions.get(t.mission).entry.flight_path_angle_deg:g} deg, which "
            "reproduces Table 4's peak g (7.5) of the 16 m flexible human-cargo vehicle."
        )
    cases += list(extra_runs.values())
    return StudyResult(
        name="sizing",
        title="Sizing: smallest rigid diameter for the parachute / SRP box (Fig. 5)",
        tables=[result, evals, fpa_table],
        checks=checks,
        notes=notes,
        parameters={
            "targets": [
                {
                    "mission": t.mission,
                    "box": t.box,
                    "bracket_m": list(t.bracket(options.reduced)),
                    "paper_diameter_m": t.paper_diameter_m,
                }
                for t in TARGETS
            ],
            "grid_step_m": step,
            "fpa_sensitivity_deg": list(fpas),
            "reduced_overrides": list(REDUCED_OVERRIDES) if options.reduced else [],
            "evaluated": {
                t.mission: [s.grid_m[i] for i in sorted(i for (m, i) in done if m == t.mission)]
                for s, t in zip(searches, TARGETS, strict=True)
            },
        },
        cases=cases,
        figures=figures,
        wall_time_s=wall,
    )


__all__ = [
    "FPA_SENSITIVITY_DEG",
    "TARGETS",
    "SizingTarget",
    "fpa_sensitivity_table",
    "grid_of",
    "interior_points",
    "paper_case",
    "run",
    "search",
]
