"""What a run shows: the progress bar on stderr and the quality table at the end."""

from __future__ import annotations

import os
import sys
import time
from typing import Optional, Sequence


class ProgressBar:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    WIDTH = 30

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.stage = ""
        self.start = time.perf_counter()

    def __call__(self, stage: str, iteration: int, max_iterations: int, cells: int, residual: float) -> None:
        if not self.enabled:
            return
        if stage != "packing" or max_iterations == 0:
            self.stage = stage
            sys.stderr.write(f"\r\033[K{stage} …")
        else:
            done = int(self.WIDTH * min(1.0, iteration / max(1, max_iterations)))
            bar = "#" * done + "." * (self.WIDTH - done)
            sys.stderr.write(
                f"\r\033[Kpacking [{bar}] it {iteration}/{max_iterations}  {cells} cells  movement {residual:.1e}"
            )
        sys.stderr.flush()

    def count(self, what: str, done: int, total: int, note: str = "") -> None:
        """Progress over a count of things (the cases of a batch): a bar, done/total, a note."""
        if not self.enabled:
            return
        filled = int(self.WIDTH * min(1.0, done / max(1, total)))
        bar = "#" * filled + "." * (self.WIDTH - filled)
        sys.stderr.write(f"\r\033[K{what} [{bar}] {done}/{total}  {note}")
        sys.stderr.flush()

    def close(self) -> None:
        """The run finished: say how long it took."""
        if self.enabled:
            sys.stderr.write(f"\r\033[Kdone in {time.perf_counter() - self.start:.2f} s\n")
            sys.stderr.flush()

    def abandon(self) -> None:
        """The run did not finish: erase the bar, so only the reason is left on the screen."""
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


class StageClock:
    """The wall time of a command, stage by stage: laps of one clock, so the stages add up to
    the time from the process's start (when the system says it: Linux; with ``startup=False``
    from now) to the last lap."""

    def __init__(self, startup: bool = True) -> None:
        self.laps: list[tuple[str, float]] = []
        self._last = time.perf_counter()
        age = process_age() if startup else None
        if age is not None:
            # The interpreter's start and the imports (numpy, meshio, the core) before main().
            self.laps.append(("startup", age))

    def lap(self, name: str) -> float:
        """End the stage `name` now; returns its seconds."""
        now = time.perf_counter()
        seconds = now - self._last
        self._last = now
        self.laps.append((name, seconds))
        return seconds

    def lap_core(self, core: Sequence[tuple[str, float]]) -> None:
        """End a call of the core: its own stages, then what the call took beyond them
        ("to Python": the arrays handed over, the binding's checks)."""
        now = time.perf_counter()
        wall = now - self._last
        self._last = now
        self.laps.extend((str(name), float(s)) for name, s in core)
        self.laps.append(("to Python", max(0.0, wall - sum(s for _, s in core))))

    @property
    def total(self) -> float:
        return sum(s for _, s in self.laps)


def process_age() -> Optional[float]:
    """Seconds since this process started, from /proc (Linux); None where there is none."""
    try:
        with open("/proc/self/stat", encoding="ascii") as f:
            # The command name (field 2) is in parentheses and may hold spaces; field 22,
            # the start time in clock ticks since boot, is the 20th after it.
            after_name = f.read().rsplit(")", 1)[1].split()
        started = int(after_name[19]) / os.sysconf("SC_CLK_TCK")
        return max(0.0, time.clock_gettime(time.CLOCK_BOOTTIME) - started)
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def format_seconds(laps: Sequence[tuple[str, float]]) -> str:
    """"total T: stage s, stage s, ..." of a StageClock's laps."""
    return f"total {sum(s for _, s in laps):.2f}: " + ", ".join(f"{k} {v:.2f}" for k, v in laps)


def packing_story(packing: dict) -> str:
    """How the packing stopped, from its statistics: the dynamics end converged, stagnated, or
    at the iteration cap, and nothing else."""
    if packing.get("converged"):
        return "converged"
    if packing.get("stagnated"):
        return "stagnated: the cell movement stopped falling"
    return "iteration cap reached"


#: The distance bands of the report's ``alignment_bands``, in its order (units of the size d).
BAND_LABELS = ("[0, 1)", "[1, 3)", ">= 3")


def band_rows(r: dict) -> list[tuple[str, str]]:
    """One table row per distance band: mean / p95 alignment and the band's edge count."""
    rows = []
    for label, band in zip(BAND_LABELS, r.get("alignment_bands") or []):
        mean, p95 = band.get("mean_deg"), band.get("p95_deg")
        value = "-" if mean is None else f"{mean:.2f} / {p95:.2f} deg"
        rows.append((f"  {label} d from boundary", f"{value} ({band.get('edges', 0)} edges)"))
    return rows


def _value(r: dict, key: str, fmt: str = "{:.4f}") -> str:
    """``r[key]`` formatted, "-" when missing or null, as it is when not a number."""
    v = r.get(key)
    if v is None:
        return "-"
    return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def aspect_rows(r: dict) -> list[tuple[str, str]]:
    """The quads' aspect ratio, mean / max: a row when the report has it (not null)."""
    if r.get("aspect_ratio_mean") is None:
        return []
    return [("aspect ratio mean / max", f"{_value(r, 'aspect_ratio_mean', '{:.2f}')} / "
                                        f"{_value(r, 'aspect_ratio_max', '{:.2f}')}")]


def size_label(r: dict) -> str:
    """What the report's ``size_ratio_*`` measure: an edge's length over the size d, or, for a
    case with a metric, its length in the metric (1 on target either way)."""
    return "size ratio" if r.get("metric_in_band") is None else "edge metric length"


def metric_rows(r: dict) -> list[tuple[str, str]]:
    """The share of elements whose two edge lengths are both within [0.7, 1.4] of the metric's:
    a row when the report has it (a case with a metric or two lengths along and across)."""
    if r.get("metric_in_band") is None:
        return []
    return [("elements within [0.7, 1.4] of the metric", _value(r, "metric_in_band", "{:.1%}"))]


def layer_rows(r: dict) -> list[tuple[str, str]]:
    """Two rows per layered loop of the report's ``boundary_layers``: its rows, thickness,
    elements, growth, wall alignment and aspect ratio (means, and the aspect ratio's max); then
    the first row's height, target against measured. Under a row that says the general figures
    above are measured outside the layers; nothing for a report without layers."""
    layers = r.get("boundary_layers") or []
    if not layers:
        return []
    rows = [("boundary layers", "eps_t, eps_g, alignment and size ratio above: outside the layers")]
    for bl in layers:
        def v(key: str, fmt: str, bl: dict = bl) -> str:
            return _value(bl, key, fmt)

        rows.append((
            f"  {bl.get('loop', '?')}",
            f"{v('rows', '{:d}')} rows (thickness {v('thickness', '{:.4g}')}), {v('elements', '{:d}')} quads "
            f"({v('fan_elements', '{:d}')} in fans), growth {v('growth_mean', '{:.3f}')} (target "
            f"{v('growth', '{:g}')}), wall alignment "
            f"{v('wall_alignment_mean_deg', '{:.2f}')} deg, aspect ratio "
            f"{v('aspect_ratio_mean', '{:.1f}')} / {v('aspect_ratio_max', '{:.1f}')}",
        ))
        rows.append((
            "    first height",
            f"target {v('first', '{:.4g}')}, mean {v('first_height_mean', '{:.4g}')} "
            f"[{v('first_height_min', '{:.4g}')}, {v('first_height_max', '{:.4g}')}], error max "
            f"{v('first_height_error_max', '{:.1%}')}, {v('first_height_within_10pct', '{:.1%}')} within 10%",
        ))
    return rows


def format_report(name: str, kind: str, r: dict, timings: list, packing: Optional[dict]) -> str:
    """The short quality table printed at the end of a run."""

    def g(key: str, fmt: str = "{:.4f}") -> str:
        return _value(r, key, fmt)

    rows = [
        ("elements", f"{g('quads', '{:d}')} quads, {g('triangles', '{:d}')} triangles, {g('nodes', '{:d}')} nodes"),
        ("valid", g("valid")),
        ("eps_t / eps_g", f"{g('eps_t')} / {g('eps_g')}"),
        ("scaled Jacobian min / mean", f"{g('scaled_jacobian_min', '{:.3f}')} / {g('scaled_jacobian_mean', '{:.3f}')}"),
        ("|angle - 90| mean / max", f"{g('angle_deviation_mean_deg', '{:.2f}')} / {g('angle_deviation_max_deg', '{:.2f}')} deg"),
        *aspect_rows(r),
        ("alignment mean / p95", f"{g('alignment_mean_deg', '{:.2f}')} / {g('alignment_p95_deg', '{:.2f}')} deg"),
        *band_rows(r),
        (f"{size_label(r)} median [p5, p95]", f"{g('size_ratio_median', '{:.3f}')} [{g('size_ratio_p5', '{:.3f}')}, {g('size_ratio_p95', '{:.3f}')}]"),
        ("  share in [0.7, 1.4]", g("size_ratio_in_range", "{:.1%}")),
        *metric_rows(r),
        *layer_rows(r),
    ]
    if packing:
        levels = packing.get("coarse_levels") or 0
        rows.append(("packing", f"{packing.get('iterations')} iterations ({packing_story(packing)}), "
                                f"{packing.get('final_cells')} face cells"
                                + (f", refined from {levels} coarser packings" if levels else "")))
    if timings:
        rows.append(("seconds", format_seconds(timings)))
    if r.get("problems"):
        rows.append(("problems", "; ".join(r["problems"][:3])))
    width = max(len(k) for k, _ in rows)
    lines = [f"{name} ({kind})"] + [f"  {k:<{width}}  {v}" for k, v in rows]
    return "\n".join(lines)


def format_region_lines(names: list[str], reports: list[dict]) -> str:
    """One line per region of a case of regions, under the quality table: its elements, eps_t,
    eps_g, minimum scaled Jacobian and validity ("" for a case of one face)."""
    if not names:
        return ""

    def g(r: dict, key: str, fmt: str) -> str:
        v = r.get(key)
        return "-" if v is None else fmt.format(v)

    width = max(len(n) for n in names)
    lines = ["  regions"]
    for name, r in zip(names, reports, strict=True):
        elements = int(r.get("quads", 0)) + int(r.get("triangles", 0))
        lines.append(
            f"    {name:<{width}}  {elements} elements, eps_t {g(r, 'eps_t', '{:.4f}')}, "
            f"eps_g {g(r, 'eps_g', '{:.4f}')}, scaled Jacobian min {g(r, 'scaled_jacobian_min', '{:.3f}')}, "
            f"valid {r.get('valid', '-')}"
        )
    return "\n".join(lines)
