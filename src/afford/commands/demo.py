"""``afford demo``: the text the terminal shows of a demo report.

The demo itself (exploring, learning, evaluating, the report folder) is
:func:`afford.experiments.demo.run_demo`; it prints nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any

import typer

from afford.commands.flags import named_as_flags
from afford.commands.messages import literal
from afford.commands.options import JsonFlag
from afford.experiments.demo import DemoConfig
from afford.experiments.formatting import percent

__all__ = ["FLAGS", "config_from_flags", "render_demo"]

#: The flag of each DemoConfig field, to name it in errors as the user typed it.
FLAGS = {
    "train_episodes": "--train-episodes",
    "test_episodes": "--test-episodes",
    "n_scenes": "--scenes",
    "seed": "--seed",
    "workers": "--workers",
}


def config_from_flags(
    *, train_episodes: int, test_episodes: int, scenes: int, seed: int, workers: int | None
) -> DemoConfig:
    """The :class:`DemoConfig` of ``afford demo``'s flags; errors name the flag.

    Raises
    ------
    InputError
        Naming the flag (``--scenes``, not the field ``n_scenes``) and the value.
    """
    # The field may come as ``n_scenes`` or already spelled ``--n-scenes``: both are renamed.
    with named_as_flags(FLAGS):
        return DemoConfig(
            train_episodes=train_episodes,
            test_episodes=test_episodes,
            n_scenes=scenes,
            seed=seed,
            workers=workers,
        )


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


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford demo`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def demo(
        out: Annotated[str, typer.Option(help="Report folder to write.")] = "afford-demo",
        train_episodes: Annotated[int, typer.Option(help="Training episodes.")] = 300,
        test_episodes: Annotated[int, typer.Option(help="Held-out episodes.")] = 100,
        scenes: Annotated[int, typer.Option(help="New scenes: prediction beside physics.")] = 3,
        seed: Annotated[int, typer.Option(help="The one seed of the whole run.")] = 0,
        workers: Annotated[int | None, typer.Option(help="Exploration processes.")] = None,
        overwrite: Annotated[bool, typer.Option(help="Replace an existing report.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """The whole loop at small scale: explore, learn, evaluate held-out, predict; a report."""
        from afford.experiments.demo import run_demo
        from afford.experiments.report import ReportInterrupted

        config = config_from_flags(
            train_episodes=train_episodes,
            test_episodes=test_episodes,
            scenes=scenes,
            seed=seed,
            workers=workers,
        )
        bar, update = progress_bar("demo")
        try:
            with bar:
                report = run_demo(out, config=config, overwrite=overwrite, progress=update)
        except ReportInterrupted as stop:
            console.print(literal(str(stop)), soft_wrap=True)
            raise
        emit(report, as_json, lambda r: print(render_demo(r)))
