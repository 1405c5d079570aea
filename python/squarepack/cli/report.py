"""What a run shows: the progress bar on stderr and the quality table at the end."""

from __future__ import annotations

import sys
import time
from typing import Optional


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


def format_report(name: str, kind: str, r: dict, timings: list, packing: Optional[dict]) -> str:
    """The short quality table printed at the end of a run."""

    def g(key: str, fmt: str = "{:.4f}") -> str:
        v = r.get(key)
        if v is None:
            return "-"
        return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)

    rows = [
        ("elements", f"{g('quads', '{:d}')} quads, {g('triangles', '{:d}')} triangles, {g('nodes', '{:d}')} nodes"),
        ("valid", g("valid")),
        ("eps_t / eps_g", f"{g('eps_t')} / {g('eps_g')}"),
        ("scaled Jacobian min / mean", f"{g('scaled_jacobian_min', '{:.3f}')} / {g('scaled_jacobian_mean', '{:.3f}')}"),
        ("|angle - 90| mean / max", f"{g('angle_deviation_mean_deg', '{:.2f}')} / {g('angle_deviation_max_deg', '{:.2f}')} deg"),
        ("alignment mean / p95", f"{g('alignment_mean_deg', '{:.2f}')} / {g('alignment_p95_deg', '{:.2f}')} deg"),
        *band_rows(r),
        ("size ratio median [p5, p95]", f"{g('size_ratio_median', '{:.3f}')} [{g('size_ratio_p5', '{:.3f}')}, {g('size_ratio_p95', '{:.3f}')}]"),
        ("  share in [0.7, 1.4]", g("size_ratio_in_range", "{:.1%}")),
    ]
    if packing:
        rows.append(("packing", f"{packing.get('iterations')} iterations ({packing_story(packing)}), "
                                f"{packing.get('final_cells')} face cells"))
    if timings:
        rows.append(("seconds", ", ".join(f"{k} {v:.2f}" for k, v in timings)))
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
