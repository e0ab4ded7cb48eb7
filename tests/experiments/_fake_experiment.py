"""A tiny registered-experiment stand-in for the machinery's tests: no physics, counts its runs."""

from __future__ import annotations

from afford._files import atomic_write_text
from afford.experiments.config import ExperimentConfig
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import Float, frozen


@frozen
class FakeConfig(ExperimentConfig):
    """The one setting of the stand-in."""

    value: Float


SIZES = {"quick": FakeConfig(value=0.5), "paper": FakeConfig(value=0.75)}

#: name -> how many times run() finished; set ``FAIL_ONCE`` to stop one run with Ctrl-C.
RUNS: dict[str, int] = {}
FAIL_ONCE: set[str] = set()


def run(ctx):
    if ctx.name in FAIL_ONCE:
        FAIL_ONCE.discard(ctx.name)
        raise KeyboardInterrupt
    RUNS[ctx.name] = RUNS.get(ctx.name, 0) + 1
    ctx.memo("fake-memo", {"experiment": ctx.name, "seed": ctx.seed}, lambda: {"kept": True})
    value = ctx.sizes["value"] + ctx.seed / 10
    return ExperimentOutput(
        results={"value": value},
        headline=[Headline(name="value", unit="%", ours=value, paper=0.6)],
    )


def render(results, folder):
    atomic_write_text(folder / "figure.png", "not really a png")
    body = f"## Body\n\nvalue = {results['value']}\n\n![a figure](figure.png)\n"
    return Rendered(markdown=body, figures=["figure.png"])


def across_seeds(runs):
    """What only several seeds give: here each seed's value, in seed order."""
    return "Across seeds: " + ", ".join(f"{run['value']:.2f}" for run in runs) + "\n"
