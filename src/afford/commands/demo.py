"""``afford demo``: the text the terminal shows of a demo report.

The demo itself (exploring, learning, evaluating, the report folder) is
:func:`afford.experiments.demo.run_demo`; it prints nothing.
"""

from __future__ import annotations

from typing import Any

from afford.experiments.demo import percent

__all__ = ["render_demo"]


def render_demo(report: dict[str, Any]) -> str:
    """A few lines for the terminal: mean accuracies, the new scenes, where the report is.

    Parameters
    ----------
    report : dict
        :func:`afford.experiments.demo.run_demo`'s report.
    """
    cv, held = report["learn"]["mean"], report["evaluate"]["mean"]
    lines = [
        f"cross-validated accuracy {percent(cv['accuracy'])} "
        f"(balanced {percent(cv['balanced_accuracy'])}, majority baseline "
        f"{percent(cv['baseline'])}) on {report['learn']['n_samples']} episodes",
        f"held-out accuracy {percent(held['accuracy'])} "
        f"(balanced {percent(held['balanced_accuracy'])}, baseline "
        f"{percent(held['baseline'])}) on {report['evaluate']['n_samples']} episodes",
    ]
    lines += [
        f"{s['scene']}: {s['agree']} of 7 behaviours predicted right" for s in report["scenes"]
    ]
    lines.append(f"report: {report['out']}/README.md ({report['wall_s']:.0f} s)")
    return "\n".join(lines)
