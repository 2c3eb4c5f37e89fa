"""Issue 13 reproducers of `analyze` and `calibrate`: every one ends in one line and exit 2,
sizes refused from the file header before anything is loaded, nothing of the user's replaced."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from softwave_cad.analysis.data_io import read_npz, read_wave_data, write_csv
from softwave_cad.analysis.identify import identify, synthetic_wave
from softwave_cad.analysis.limits import DataLimits
from softwave_cad.cli import main
from softwave_cad.foundation.errors import InputError

K = 2 * np.pi / 140.0
F = 0.25
X = np.linspace(0.0, 280.0, 41)
T = np.arange(0.0, 8.0, 1.0 / 15.0)
Y = synthetic_wave(T, X, 1.0, 0.2, K, 2 * np.pi * F)
MAX_LINE = 300


def run_process(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """The CLI in a separate process (for inputs that could hang a reader)."""
    return subprocess.run([sys.executable, "-c", "from softwave_cad.cli import main; main()",
                           *args], capture_output=True, text=True, timeout=timeout,
                          check=False)


@pytest.fixture
def run(capfd):
    """The CLI's ``main`` in this process: (returncode, stdout, stderr) as a process would
    give them (a traceback escapes as the exception itself and fails the test)."""
    def call(*args: str) -> subprocess.CompletedProcess:
        capfd.readouterr()
        try:
            main(list(args))
            code = 0
        except SystemExit as exc:
            code = int(exc.code or 0)
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess(list(args), code, out, err)
    return call


def refused(proc: subprocess.CompletedProcess, *words: str) -> str:
    """Exit 2, exactly one line on stderr, no traceback, holding every word."""
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(lines[0]) <= MAX_LINE, lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def npy_bytes(header: dict, data: bytes = b"") -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    return buf.getvalue() + data


def npz_of(path, members: dict[str, bytes], compress: bool = False):
    mode = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(path, "w", compression=mode) as zf:
        for name, blob in members.items():
            zf.writestr(f"{name}.npy", blob)
    return path


def arr_bytes(a) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


# --- reproducers of the issue, through the command line --------------------------------------

def test_crowded_time_stamps_refused_before_any_work(tmp_path, run):
    """200 frames 1 ms apart and a few 1e5 s later ask for a 8e8-frequency spectrum."""
    t = np.concatenate([np.arange(200) * 1e-3, 1e5 + np.arange(5)])
    y = synthetic_wave(t, X, 1.0, 0.2, K, 2 * np.pi * F)
    p = tmp_path / "crowded.npz"
    np.savez(p, t=t, x=X, y=y)
    refused(run("analyze", str(p)), "frequency search", "> limit", "--max-spectrum")
    with pytest.raises(InputError, match="spectrum needs"):
        identify(t, X, y)


def test_zip_bomb_refused_from_the_header(tmp_path, run):
    """A member whose header announces 3.2 GB (20000 x 20000 float64) is refused without being
    unpacked: only its header is read."""
    head = {"descr": "<f8", "fortran_order": False, "shape": (20_000, 20_000)}
    p = npz_of(tmp_path / "bomb.npz", {"t": arr_bytes(np.arange(20_000.0)),
                                       "x": arr_bytes(np.arange(20_000.0)),
                                       "y": npy_bytes(head, bytes(1 << 20))}, compress=True)
    assert p.stat().st_size < 1 << 20
    refused(run("analyze", str(p)), "400000000 samples > limit", "--max-samples")


def test_header_claiming_1e12_elements(tmp_path, run):
    head = {"descr": "<f8", "fortran_order": False, "shape": (1_000_000, 1_000_000)}
    p = npz_of(tmp_path / "claim.npz", {"t": arr_bytes(np.arange(1_000_000.0)),
                                        "x": arr_bytes(np.arange(1_000_000.0)),
                                        "y": npy_bytes(head)})
    refused(run("analyze", str(p)), "> limit")


def test_npz_whose_data_is_shorter_than_its_header(tmp_path, run):
    head = {"descr": "<f8", "fortran_order": False, "shape": (T.size, X.size)}
    p = npz_of(tmp_path / "short.npz", {"t": arr_bytes(T), "x": arr_bytes(X),
                                        "y": npy_bytes(head, bytes(80))})
    refused(run("analyze", str(p)), "holds 80 bytes", "announces")


@pytest.mark.parametrize("members, words", [
    ({"t": np.array([]), "x": np.array([]), "y": np.zeros((0, 0))}, "is empty"),
    ({"t": np.zeros(3, dtype=[("a", "<f8"), ("b", "<i4")]), "x": X, "y": Y[:3]}, "structured"),
    ({"t": T, "x": X, "y": Y > 0}, "dtype bool"),
    ({"t": T, "x": X.astype(str), "y": Y}, "integer or float"),
    ({"t": T, "x": X, "y": Y.astype(complex)}, "integer or float"),
    ({"t": T, "x": X, "y": Y[None]}, "2 dimension"),
])
def test_npz_arrays_of_the_wrong_kind(tmp_path, members, words, run):
    p = tmp_path / "bad.npz"
    np.savez(p, **members)
    refused(run("analyze", str(p)), words)


def test_npz_integer_and_fortran_arrays_are_read_exactly(tmp_path):
    p = npz_of(tmp_path / "ok.npz", {"t": arr_bytes(np.arange(T.size, dtype=np.int32)),
                                     "x": arr_bytes(X.astype(np.float32)),
                                     "y": arr_bytes(np.asfortranarray(Y))})
    rec = read_npz(p)
    assert np.array_equal(rec.t, np.arange(T.size)) and rec.t.dtype == float
    assert np.array_equal(rec.x, X.astype(np.float32).astype(float))
    assert np.array_equal(rec.y, Y)


def test_object_npz_refused_without_unpickling(tmp_path, run):
    p = npz_of(tmp_path / "obj.npz", {
        "t": npy_bytes({"descr": "|O", "fortran_order": False, "shape": (3,)}, b"junk"),
        "x": arr_bytes(X), "y": arr_bytes(Y)})
    refused(run("analyze", str(p)), "object")


def test_positions_near_1e_minus_300(tmp_path, run):
    p = write_csv(tmp_path / "tiny.csv", T, X * 1e-300, Y)
    refused(run("analyze", str(p)), "positions `x`", "apart")


def test_times_of_1e300_seconds(tmp_path, run):
    p = tmp_path / "huge.npz"
    np.savez(p, t=T * 1e300 + 1e300, x=X, y=Y)
    refused(run("analyze", str(p)), "times `t`", "> 1e+09 s")


def test_deflections_beyond_a_km_and_infinite(tmp_path, run):
    p = tmp_path / "big.npz"
    np.savez(p, t=T, x=X, y=Y * 1e200)
    refused(run("analyze", str(p)), "deflections `y`")
    y = Y.copy()
    y[3, 4] = np.inf
    np.savez(p, t=T, x=X, y=y)
    refused(run("analyze", str(p)), "inf")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this system")
def test_fifo_as_data_is_refused_not_read(tmp_path):
    for name in ("pipe.csv", "pipe.npz"):
        fifo = tmp_path / name
        os.mkfifo(fifo)
        refused(run_process("analyze", str(fifo), timeout=30), "not a regular file")
    fifo = tmp_path / "cal.csv"
    os.mkfifo(fifo)
    refused(run_process("calibrate", str(fifo), "--channels", "12", "--youngs-modulus-mpa",
                        "0.97", timeout=30), "not a regular file")


def test_empty_files_are_refused_not_aborted(tmp_path, run):
    for name in ("e.npz", "e.csv"):
        (tmp_path / name).write_bytes(b"")
        refused(run("analyze", str(tmp_path / name)), "empty")
    (tmp_path / "z.npz").write_bytes(b"PK\x05\x06" + bytes(18))   # an empty zip archive
    refused(run("analyze", str(tmp_path / "z.npz")), "lacks array")
    (tmp_path / "g.npz").write_bytes(b"not a zip at all")
    refused(run("analyze", str(tmp_path / "g.npz")), "not a readable NPZ")


def test_infinite_youngs_modulus_is_named(tmp_path, run):
    data = tmp_path / "c.csv"
    data.write_text("p_mbar,angle_rad\n200,0.2\n400,0.4\n")
    for e in ("inf", "nan", "-1", "1e300"):
        line = refused(run("calibrate", str(data), "--channels", "12",
                           "--youngs-modulus-mpa", e), "youngs_modulus_mpa")
        assert "angle sign" not in line


@pytest.mark.parametrize("cell, words", [
    ("true", "'true' is not a number"), ("1_0", "'1_0' is not a number"),
    ("inf", "'inf' is not a number"), (" 2.5.1", "not a number"),
    ("1e999", "beyond the float range"), ("\u0663", "not a number"), ("1e", "not a number"),
])
def test_csv_strings_and_bools_are_not_numbers(tmp_path, cell, words, run):
    p = tmp_path / "s.csv"
    p.write_text("t_s,0,10,20,30,40,50,60,70,80,90,100\n0.0," + ",".join([cell] * 11) + "\n")
    refused(run("analyze", str(p)), "row 2", words)
    c = tmp_path / "c.csv"
    c.write_text(f"p_mbar,angle_rad\n200,{cell}\n400,0.4\n")
    refused(run("calibrate", str(c), "--channels", "12", "--youngs-modulus-mpa", "0.97"),
            "row 2", words)


def test_huge_cells_and_long_values_are_cut(tmp_path, run):
    p = tmp_path / "cell.csv"
    p.write_text("t_s,0,10\n0," + "9" * 200_000 + ",1\n")
    refused(run("analyze", str(p)), "line 2", "characters")
    p.write_text("t_s,0,10\n0," + "x" * 900 + ",1\n")
    line = refused(run("analyze", str(p)), "is not a number")
    assert "x" * 100 not in line
    p.write_text("time" + "q" * 900 + ",0,10\n0,1,2\n")
    line = refused(run("analyze", str(p)), "`t_s`")
    assert "q" * 100 not in line


def test_size_limits_are_options(tmp_path, run):
    p = write_csv(tmp_path / "w.csv", T, X, Y)
    refused(run("analyze", str(p), "--max-frames", "50"), "lines > limit 50 frames")
    refused(run("analyze", str(p), "--max-positions", "10"), "41 positions > limit 10")
    refused(run("analyze", str(p), "--max-samples", "1000"), "> limit 1000")
    refused(run("analyze", str(p), "--max-file-mb", "0.001"), "bytes > limit 1048")
    refused(run("analyze", str(p), "--max-cell-chars", "16"), "characters > limit 16")
    n = tmp_path / "w.npz"
    np.savez(n, t=T, x=X, y=Y)
    refused(run("analyze", str(n), "--max-frames", "50"), "120 frames > limit 50")
    lim = DataLimits(max_samples=100)
    with pytest.raises(InputError, match="samples > limit 100"):
        read_wave_data(n, lim)
    assert run("analyze", str(n), "--frequency", "0.25").returncode == 0


# --- never over a user's file -------------------------------------------------------------

def _no_temporaries(folder):
    return [q.name for q in folder.iterdir() if q.name.startswith(".") or "tmp" in q.name]


def test_analyze_output_refuses_existing_files(tmp_path, run):
    data = write_csv(tmp_path / "w.csv", T, X, Y)
    out = tmp_path / "out"
    out.mkdir()
    mine = out / "analysis.json"
    mine.write_text("the user's own file\n")
    refused(run("analyze", str(data), "-o", str(out)), "analysis.json exists", "--force")
    assert mine.read_text() == "the user's own file\n"
    assert sorted(q.name for q in out.iterdir()) == ["analysis.json"]
    proc = run("analyze", str(data), "-o", str(out), "--force", "--json")
    assert proc.returncode == 0, proc.stderr
    assert mine.read_text().startswith("{")
    assert not _no_temporaries(out)
    afile = tmp_path / "afile"
    afile.write_text("keep")
    refused(run("analyze", str(data), "-o", str(afile)), "is a file")
    assert afile.read_text() == "keep"


def test_calibrate_output_refuses_existing_files(tmp_path, run):
    data = tmp_path / "c.csv"
    data.write_text("p_mbar,angle_rad\n200,0.2\n400,0.4\n")
    out = tmp_path / "cal"
    out.mkdir()
    (out / "calibration.toml").write_text("mine\n")
    refused(run("calibrate", str(data), "--channels", "12", "--youngs-modulus-mpa", "0.97",
                "-o", str(out)), "calibration.toml exists")
    assert (out / "calibration.toml").read_text() == "mine\n"
    proc = run("calibrate", str(data), "--channels", "12", "--youngs-modulus-mpa", "0.97",
               "-o", str(out), "--force")
    assert proc.returncode == 0, proc.stderr
    assert "gamma = " in (out / "calibration.toml").read_text()
    assert not _no_temporaries(out)


def test_absurd_given_frequency_and_wavenumber_are_named(tmp_path, run):
    p = write_csv(tmp_path / "w.csv", T, X, Y)
    for f in ("1e300", "inf", "nan", "-1", "0"):
        refused(run("analyze", str(p), "--frequency", f), "`frequency_hz`")
    with pytest.raises(InputError, match="wavenumber_per_mm"):
        identify(T, X, Y, frequency_hz=F, wavenumber_per_mm=1e300)
    ok = run("analyze", str(p), "--frequency", "0.25", "--json")
    assert ok.returncode == 0 and '"frequency_hz": 0.25' in ok.stdout


def test_crowded_positions_refused_by_the_wavenumber_search():
    """500 positions 0.1 um apart and 12 along 280 mm: the median spacing asks for spectra of
    6.7e7 values; refused by name, and accepted with the wavenumber given."""
    x = np.concatenate([100.0 + np.arange(500) * 1e-4, np.linspace(0.0, 280.0, 12)])
    y = synthetic_wave(T, x, 1.0, 0.2, K, 2 * np.pi * F)
    with pytest.raises(InputError,
                       match="wavenumber search: the search spectrum needs .* values > limit"):
        identify(T, x, y, frequency_hz=F)
    fit = identify(T, x, y, frequency_hz=F, wavenumber_per_mm=K)
    assert abs(fit.u_plus - 1.0) < 1e-8 and abs(fit.u_minus - 0.2) < 1e-8
