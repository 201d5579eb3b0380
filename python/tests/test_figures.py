# SPDX-License-Identifier: Apache-2.0
"""The figure script runs on shortened scenarios and writes every figure with its caption."""
import subprocess
import sys

from epclutch import figures

EXPECTED = ["3.1", "3.2", "3.3", "4.1", "4.2", "4.3", "4.4", "4.6", "5.2", "5.3", "5.4", "5.5", "5.6", "5.11", "5.12", "5.13",
            "6.3", "6.4", "6.5", "6.6", "6.7", "6.8", "6.9", "6.10"]


def test_every_issue_figure_is_registered():
    assert sorted(figures.FIGURES, key=lambda s: tuple(map(int, s.split(".")))) == EXPECTED


def test_quick_run_writes_every_figure_and_caption(src, tmp_path):
    r = subprocess.run([sys.executable, "-m", "epclutch.figures", str(tmp_path), "--quick"], capture_output=True, text=True, cwd=src)
    assert r.returncode == 0, r.stderr
    for n in EXPECTED:
        png, txt = tmp_path / f"fig-{n}.png", tmp_path / f"fig-{n}.txt"
        assert png.stat().st_size > 20_000, n
        caption = txt.read_text().strip()
        assert caption.startswith(f"Figure {n}") and "\n" not in caption, caption
        assert "epclutch" in caption or "scenarios/" in caption or ".toml" in caption, caption
    bad = subprocess.run([sys.executable, "-m", "epclutch.figures", str(tmp_path), "--only", "9.9"], capture_output=True, text=True, cwd=src)
    assert bad.returncode == 2 and "unknown figures" in bad.stderr
