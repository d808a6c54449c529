"""granflow plot flow / plot frame: figures from HDF5 outputs of real runs."""
from __future__ import annotations

import h5py
import numpy as np
import pytest
from PIL import Image

from granflow.cli import main
from granflow.cli.plot import load_snapshot
from granflow.experiment import run_experiment
from granflow.viz.flow_curves import plot_flow_curves, read_flow
from tests.conftest import build
from tests.diagnostics.test_flow import discharge_config


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("plot")
    paths = []
    for k, line in enumerate((0.0, -0.005)):
        raw = discharge_config([{"kind": "flow", "line_y": line, "every": 2e-3},
                                {"kind": "snapshots", "every_steps": 4000}], duration=0.12)
        raw["walls"].append({"id": "lid", "points": [[-0.1, 0.08], [0.3, 0.08]],
                             "material": "steel", "groups": ["top"]})
        raw["events"] = [{"at": 0.05, "remove": ["top"]}]
        path = d / f"run{k}.h5"
        run_experiment(build(raw), path, echo=lambda *a: None, progress=False)
        paths.append(path)
    return paths


def non_blank(path) -> bool:
    with Image.open(path) as im:
        return len(np.unique(np.asarray(im.convert("RGB")).reshape(-1, 3), axis=0)) > 4


def test_flow_timeseries_in_the_output(outputs):
    data = read_flow(outputs[0])
    assert set(data) == {"t", "count", "cumulative", "rate", "mass", "mass_cumulative",
                         "mass_rate"}
    assert data["cumulative"][-1] == 5 and data["t"][0] == 0.0
    with h5py.File(outputs[0]) as f:
        assert f["summary"].attrs["flow.total"] == 5


@pytest.mark.parametrize("extra", [[], ["--rate"], ["--mass"], ["--rate", "--mass"]])
def test_plot_flow_cli(outputs, tmp_path, extra):
    png = tmp_path / "flow.png"
    rc = main(["plot", "flow", *map(str, outputs), "--labels", "line 0,line -5 mm", *extra,
               "-o", str(png)])
    assert rc == 0 and non_blank(png)


def test_plot_flow_errors(outputs, tmp_path, capsys):
    png = tmp_path / "flow.png"
    assert main(["plot", "flow", *map(str, outputs), "--labels", "one", "-o", str(png)]) == 2
    assert "2 files" in capsys.readouterr().err
    empty = tmp_path / "empty.h5"
    with h5py.File(empty, "w") as f:
        f.create_group("timeseries/energy")
    assert main(["plot", "flow", str(empty), "-o", str(png)]) == 2
    assert "no /timeseries/flow" in capsys.readouterr().err
    assert main(["plot"]) == 2
    with pytest.raises(ValueError, match="quantity"):
        plot_flow_curves(outputs, out=png, quantity="total")


def test_plot_frame_cli(outputs, tmp_path):
    first, last = load_snapshot(outputs[0], 0), load_snapshot(outputs[0], -1)
    assert last["time"] > 0.05 > first["time"]
    assert len(first["walls"]) == 2 and len(last["walls"]) == 1   # the lid was removed at 0.05 s
    for k, colour in ((0, "layer"), (-1, "speed"), (1, "material"), (2, "none")):
        png = tmp_path / f"frame{k}.png"
        rc = main(["plot", "frame", str(outputs[0]), "--snapshot", str(k), "--colour-by", colour,
                   "--size-px", "300", "-o", str(png)])
        assert rc == 0 and non_blank(png)
    assert main(["plot", "frame", str(outputs[0]), "--snapshot", "99", "-o",
                 str(tmp_path / "x.png")]) == 2


def test_rate_window_and_mean_rate(outputs, tmp_path, capsys):
    from granflow.viz.flow_curves import mean_rate

    data = read_flow(outputs[0])
    with h5py.File(outputs[0]) as f:
        expected = f["summary"].attrs["flow.mean_rate"]
    m = mean_rate(data["t"], data["cumulative"])
    assert m is not None and m[0] == pytest.approx(expected, rel=1e-12)
    png = tmp_path / "rate.png"
    assert main(["plot", "flow", str(outputs[0]), "--rate", "--window", "0.01",
                 "-o", str(png)]) == 0 and non_blank(png)
    assert main(["plot", "flow", str(outputs[0]), "--window", "0.01", "-o", str(png)]) == 2
    assert "with --rate" in capsys.readouterr().err
    assert main(["plot", "flow", str(outputs[0]), "--rate", "--window", "1e-5",
                 "-o", str(png)]) == 2
    assert "shorter than the sampling interval" in capsys.readouterr().err


def test_smoothing_keeps_a_constant_and_the_area_of_a_pulse():
    from granflow.viz.flow_curves import smoothed

    t = np.arange(1, 101) * 1e-3
    assert np.allclose(smoothed(t, np.full(100, 7.0), 0.005), 7.0, rtol=0, atol=1e-12)
    pulse = np.zeros(100)
    pulse[50] = 1000.0
    s = smoothed(t, pulse, 0.005)
    assert np.count_nonzero(s) == 5 and s.sum() == pytest.approx(1000.0, rel=1e-12)


def test_layer_colours_distinct_up_to_twenty():
    from granflow.viz.frames import colours_by_layer, layer_palette

    for n in (8, 10, 20):
        c = colours_by_layer(np.arange(n))
        assert len(np.unique(c, axis=0)) == n
    assert len(layer_palette(10)) == 10
    # neighbouring layers contrast in lightness (dark/light alternating)
    lum = layer_palette(10)[:, :3] @ np.array([0.299, 0.587, 0.114])
    assert np.all(np.abs(np.diff(lum)) > 0.05)


def test_frame_title_scale_bar_and_fixed_speed_bar(outputs, tmp_path):
    from granflow.viz.frames import scale_length

    assert [scale_length(w) for w in (0.3, 0.2, 1.0, 0.04)] == [0.05, 0.02, 0.2, 0.005]
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    for k, png in ((0, a), (-1, b)):
        assert main(["plot", "frame", str(outputs[0]), "--snapshot", str(k), "--colour-by",
                     "speed", "--speed-max", "0.5", "--size-px", "300",
                     "--limits=-0.05,0.25,-0.02,0.1", "-o", str(png)]) == 0
    with Image.open(a) as ia, Image.open(b) as ib:
        assert ia.mode == "P" and ia.size == ib.size
        pa, pb = np.asarray(ia.convert("RGB")), np.asarray(ib.convert("RGB"))
    # a colour bar band below the picture; the same scale in both frames
    assert len(np.unique(pa[-40:-20].reshape(-1, 3), axis=0)) > 20
    assert np.abs(pa[-56:].astype(int) - pb[-56:]).mean() < 2.0
