"""python -m lumen_cpp bench: the --scaling tables and fits, and --peer without the peer. These only
check that the benches run and report sensible figures, on tiny scenes; nothing here is timed."""
from __future__ import annotations

import math
import re

from lumen_cpp.__main__ import main


def run_bench(capsys, *argv: str) -> str:
    """`python -m lumen_cpp bench ARGV...` in this process; asserts exit 0, returns stdout."""
    code = main(["bench", *argv])
    out = capsys.readouterr().out
    assert code == 0, out
    return out


def number(cell: str) -> float:
    """A table cell as a float: "8,002" -> 8002, "128²" -> 128, "105%" -> 105, "nan" -> nan."""
    return float(cell.replace(",", "").rstrip("²%"))


def table(out: str, title: str) -> list[list[float]]:
    """The rows of the table printed after the line starting with `title`: the lines after its
    header's dashes, up to the first line that is not a row of numbers."""
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(title))
    dashes = next(i for i in range(start, len(lines)) if set(lines[i]) == {"-"})
    rows = []
    for line in lines[dashes + 1:]:
        if not re.fullmatch(r"[\s\d.,²%na-]+", line) or not line.strip():
            break
        rows.append([number(cell) for cell in line.split()])
    return rows


def assert_positive_finite(rows: list[list[float]], columns: int) -> None:
    assert rows
    for row in rows:
        assert len(row) == columns, row
        assert all(math.isfinite(v) and v > 0 for v in row), row


def test_scaling_reports_tables_and_exponents(capsys):
    out = run_bench(capsys, "--scaling", "--scaling-triangles", "2k,8k", "--scaling-sizes", "64,128",
                    "--scaling-speedup", "8k", "--repeats", "1")

    # triangles, ms/frame, ns/triangle, peak MB, B/triangle
    by_triangles = table(out, "against triangles, at 1024²")
    assert_positive_finite(by_triangles, 5)
    assert len(by_triangles) == 2
    assert 1_000 < by_triangles[0][0] < 4_000 and 6_000 < by_triangles[1][0] < 12_000
    for tris, ms, ns_per, mb, bytes_per in by_triangles:
        assert math.isclose(ns_per, ms * 1e6 / tris, rel_tol=0.01, abs_tol=0.1)
        assert math.isclose(bytes_per, mb * 2 ** 20 / tris, rel_tol=0.01, abs_tol=0.1)

    # image, pixels, ms/frame, ns/pixel, peak MB, B/pixel
    by_pixels = table(out, "against pixels, at 100,000 triangles")
    assert_positive_finite(by_pixels, 6)
    assert [row[:2] for row in by_pixels] == [[64, 64 * 64], [128, 128 * 128]]

    # triangles, 1 thread ms, 2 threads ms, speed-up, efficiency
    speedup = table(out, "from 1 to 2 threads")
    assert_positive_finite(speedup, 5)
    tris, one, two, ratio, _ = speedup[0]
    assert math.isclose(ratio, one / two, rel_tol=0.02)

    exponents = re.findall(r"exponent of time against (triangle|pixel)s: +(-?\d+\.\d+)", out)
    assert [unit for unit, _ in exponents] == ["triangle", "pixel"]
    assert all(math.isfinite(float(value)) for _, value in exponents)
    assert out.count("time   ≈") == 2 and out.count("memory ≈") == 2


def test_scaling_rejects_a_bad_list(capsys):
    assert main(["bench", "--scaling", "--scaling-sizes", "64,big"]) == 1
    assert "--scaling-sizes" in capsys.readouterr().err


def test_peer_missing_still_times_lumen(capsys, tmp_path):
    out = run_bench(capsys, "--peer", "--peer-dir", str(tmp_path / "nonexistent"), "--peer-triangles", "2k",
                    "--peer-lights", "1", "--frames", "1", "--repeats", "1", "--size", "64")
    assert "timing lumen_cpp alone" in out
    assert "no gl_bench.py in" in out
    rows = [line.split() for line in out.splitlines() if re.match(r"\s+2,\d{3}\s", line)]
    assert len(rows) == 2  # shadows off and on
    for row in rows:
        llvmpipe_ms, lumen_ms = float(row[3]), float(row[4])
        assert math.isnan(llvmpipe_ms)
        assert math.isfinite(lumen_ms) and lumen_ms > 0


def test_shadow_rate_replays_the_frames_own_rays(capsys):
    out = run_bench(capsys, "--shadow-rate", "--peer-triangles", "2k", "--size", "64", "--repeats", "1")
    rows = table(out, "shadow rays of the bench scene")
    assert len(rows) == 1
    tris, rays, raw, in_render, ratio, inside = rows[0]
    assert 1_000 < tris < 4_000
    # A 64² frame of the bench scene: most of its pixels see the ground or a sphere lit by light 0.
    assert 500 < rays <= 64 * 64
    assert "the replay recorded" not in out  # the replay traced exactly the render's rays
    assert math.isfinite(raw) and raw > 0 and math.isfinite(inside) and inside > 0
