"""``afford sensor list`` and ``afford sensor info``: through the CLI's own ``main`` (its error
handling: one line, exit 2), on a throwaway app that :func:`register` fills, and through
``afford.cli``'s app once it registers them."""

from __future__ import annotations

import json
import math

import pytest
import typer

from afford import cli
from afford.commands import sensor_cli
from afford.sensors import PRESETS


@pytest.fixture
def afford(monkeypatch, capsys):
    """``afford(*argv) -> (exit code, stdout, stderr)`` on an app holding only ``sensor``."""
    app = typer.Typer(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)

    @app.callback()
    def _root() -> None:
        """A throwaway CLI."""

    sensor_cli.register(app, emit=cli.emit, progress_bar=cli.progress_bar, console=cli.console)
    monkeypatch.setattr(cli, "app", app)

    def run(*argv: str) -> tuple[int, str, str]:
        code = cli.main(list(argv))
        out, err = capsys.readouterr()
        return code, out, err

    return run


def one_line(text: str) -> str:
    lines = text.splitlines()
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


def test_list_shows_every_preset(afford):
    code, out, err = afford("sensor", "list", "--json")
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert [r["name"] for r in rows] == list(PRESETS)
    by_name = {r["name"]: r for r in rows}
    assert by_name["vlp16"] == {
        "name": "vlp16",
        "kind": "lidar",
        "image_shape": [16, 450],
        "rays_per_frame": 7200,
        "note": by_name["vlp16"]["note"],
    }
    assert by_name["kurt3d"]["rays_per_frame"] == 720 * 720
    assert by_name["kurt3d"]["image_shape"] == [360, 360]
    assert by_name["d435"]["kind"] == "depth_camera"
    assert all(r["note"] for r in rows)

    code, out, _ = afford("sensor", "list")
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == 1 + len(PRESETS) and lines[0].split()[:2] == ["name", "kind"]
    assert lines[2].split()[:5] == ["vlp16", "lidar", "16", "x", "450"]


def test_info_json_parses_with_the_geometry(afford):
    code, out, err = afford("sensor", "info", "vlp16", "--json")
    assert code == 0 and err == ""
    info = json.loads(out)
    assert info["name"] == "vlp16" and info["kind"] == "lidar" and info["png"] is None
    assert info["lowest_ray_floor_m"] == pytest.approx(
        0.14 + 0.52 / math.tan(math.radians(15)), abs=1e-4
    )
    assert info["rays_per_frame"] == 7200 and info["grid_coverage"] == 1.0
    assert info["body_in_image"] is False

    code, out, _ = afford("sensor", "info", "kurt3d")
    assert code == 0
    assert out.startswith("kurt3d: image 360 x 360, 518400 rays per frame")
    assert "robot's body" in out


def test_png_is_written_and_not_replaced_without_overwrite(afford, tmp_path):
    png = tmp_path / "vlp16.png"
    code, out, _ = afford("sensor", "info", "vlp16", "--png", str(png), "--json")
    assert code == 0 and json.loads(out)["png"] == str(png)
    first = png.read_bytes()
    assert first.startswith(b"\x89PNG\r\n\x1a\n")

    code, out, err = afford("sensor", "info", "hdl64", "--png", str(png))
    assert code == 2 and out == ""
    line = one_line(err)
    assert line.startswith("error: --png:") and "--overwrite" in line
    assert png.read_bytes() == first

    code, _, _ = afford("sensor", "info", "hdl64", "--png", str(png), "--overwrite")
    assert code == 0 and png.read_bytes() != first
    assert [p.name for p in tmp_path.iterdir()] == ["vlp16.png"]  # no temporary left


def test_unknown_preset_is_one_line_naming_name(afford, tmp_path):
    png = tmp_path / "x.png"
    code, out, err = afford("sensor", "info", "vlp17", "--png", str(png))
    assert code == 2 and out == ""
    line = one_line(err)
    assert line.startswith("error: NAME: is neither a preset") and "'vlp17'" in line
    assert "vlp16" in line  # the presets are listed
    assert not png.exists()


@pytest.mark.parametrize(
    ("data", "named"),
    [
        ({"kind": "lidar", "pose": [0.1, 0, 0.5, 0, 0, 0], "beams": 16}, "vertical_fov_deg"),
        ({"preset": "vlp16", "vertical_fov_deg": [-95.0, 15.0]}, "vertical_fov_deg"),
        ({"preset": "vlp99"}, "preset"),
        ({"kind": "sonar"}, "kind"),
    ],
)
def test_a_bad_sensor_file_is_one_line_and_writes_nothing(afford, tmp_path, data, named):
    path = tmp_path / "sensor.json"
    path.write_text(json.dumps(data))
    png = tmp_path / "x.png"
    code, out, err = afford("sensor", "info", str(path), "--png", str(png))
    assert code == 2 and out == ""
    line = one_line(err)
    assert line.startswith("error: NAME") and named in line
    assert not png.exists()


def test_a_sensor_file_changing_a_preset(afford, tmp_path):
    path = tmp_path / "high.json"
    path.write_text(json.dumps({"preset": "vlp16", "pose": [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]}))
    code, out, _ = afford("sensor", "info", str(path), "--json")
    assert code == 0
    info = json.loads(out)
    assert info["name"] == str(path) and info["origin_m"] == [0.0, 0.0, 1.0]
    assert info["lowest_ray_floor_m"] == pytest.approx(1.0 / math.tan(math.radians(15)), abs=1e-4)


def test_a_png_with_no_picture_format_is_refused(afford, tmp_path):
    code, _, err = afford("sensor", "info", "vlp16", "--png", str(tmp_path / "x.xyz"))
    assert code == 2 and one_line(err).startswith("error: --png:")
    assert not list(tmp_path.iterdir())


def test_the_cli_registers_the_sensor_commands(capsys):
    names = [group.name for group in cli.app.registered_groups]
    assert "sensor" in names
    assert cli.main(["sensor", "list", "--json"]) == 0
    assert [r["name"] for r in json.loads(capsys.readouterr().out)] == list(PRESETS)
