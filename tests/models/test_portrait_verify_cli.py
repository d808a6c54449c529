"""`granflow portrait` and `granflow verify thesis-ch4` (the full verify run is slow)."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.analysis.portrait import portrait
from granflow.cli import main


@pytest.mark.parametrize("model", ["hooke", "hertz", "hysteretic", "luding"])
def test_portrait_cli_writes_a_figure(model, tmp_path, capsys):
    out = tmp_path / f"{model}.png"
    assert main(["portrait", model, "--set", "friction=0.4", "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
    assert "portrait of" in capsys.readouterr().out


def test_portrait_rejects_unknown_keys(tmp_path, capsys):
    assert main(["portrait", "luding", "--set", "nope=1", "-o", str(tmp_path / "x.png")]) == 2
    assert "allowed" in capsys.readouterr().err


def test_portrait_follows_the_force_law():
    p = portrait("luding", {"k1": 2e6, "k2": 1e7, "kc": 2e6}, delta_max=1e-4)
    assert p.fn.max() == pytest.approx(1e6 * 1.6e-4)  # loading line to 1.6 delta_max
    assert -p.fn[p.delta < 1.0001e-4].min() <= p.notes["f_pull"] * 1.6 + 1e-9
    assert not p.active[-1] and p.fn[-1] == 0.0  # pulled off, history reset
    h = portrait("hooke", {"friction": 0.5})
    assert np.max(np.abs(h.ft)) == pytest.approx(h.ft_limit)  # Coulomb cap


@pytest.mark.slow
def test_verify_thesis_ch4_quick(tmp_path, capsys):
    assert main(["verify", "thesis-ch4", "--quick", "--out", str(tmp_path)]) == 0
    for name in ("fig40_contact_time_vs_beta.png", "fig42_restitution_vs_beta.png",
                 "fig45_psi.png", "fig51_local_damping_contact_time.png", "results.md",
                 "psi_fits.csv"):
        assert (tmp_path / name).exists(), name
