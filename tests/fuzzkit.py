"""Tools of the fuzz suite (tests/test_fuzz.py) and the issue-13 reproducers: the CLI run
in-process as a user runs it (``main``: exit code, stdout, stderr, time), a digest of a
folder tree, and the seeded mutations of the templates."""

from __future__ import annotations

import contextlib
import copy
import hashlib
import io
import math
import os
import random
import stat
import time
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TEMPLATES = ROOT / "templates"


@dataclass
class Run:
    code: int
    out: str
    err: str
    seconds: float

    @property
    def text(self) -> str:
        return self.out + self.err


def run_main(*args: str) -> Run:
    """``softwave_cad.cli.main(args)`` in this process: its exit code, stdout, stderr and
    wall time; any exception escaping ``main`` is returned as a traceback in ``err``."""
    import traceback

    from softwave_cad.cli import main

    out, err = io.StringIO(), io.StringIO()
    t0 = time.perf_counter()
    code = -1
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(list(args))
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:  # noqa: BLE001 - the point is to see it
            err.write(traceback.format_exc())
            code = -2
    return Run(code, out.getvalue(), err.getvalue(), time.perf_counter() - t0)


def tree_digest(root: Path, skip: Callable[[Path], bool] = lambda p: False) -> dict[str, str]:
    """Every entry under ``root`` (not following symlinks) -> kind and content hash / link
    target / mode; ``skip(path)`` leaves a subtree out."""
    out: dict[str, str] = {}
    root = Path(root)
    if not os.path.lexists(root):
        return out
    stack = [root]
    while stack:
        p = stack.pop()
        if skip(p):
            continue
        st = os.lstat(p)
        rel = str(p.relative_to(root))
        if stat.S_ISLNK(st.st_mode):
            out[rel] = "link:" + os.readlink(p)
        elif stat.S_ISDIR(st.st_mode):
            out[rel] = f"dir:{oct(st.st_mode & 0o777)}"
            stack.extend(sorted(p.iterdir()))
        elif stat.S_ISREG(st.st_mode):
            out[rel] = "file:" + hashlib.sha256(p.read_bytes()).hexdigest()
        else:
            out[rel] = f"special:{stat.S_IFMT(st.st_mode)}"
    return out


def leftover_temporaries(root: Path) -> list[Path]:
    """The tool's temporary/old build folders and temporary files anywhere under ``root``."""
    hits = []
    for dirpath, dirnames, filenames in os.walk(root):
        for n in dirnames + filenames:
            if n.startswith(".") and (".tmp-" in n or ".old-" in n or n.endswith(".tmp")):
                hits.append(Path(dirpath) / n)
    return hits


def template(name: str) -> dict[str, Any]:
    return tomllib.loads((TEMPLATES / f"{name}.toml").read_text())


# fields a template leaves to their defaults: mutated too
OPTIONAL_FIELDS = {
    "actuation.p1_hat_mbar": 500.0, "actuation.p2_hat_mbar": 450.0,
    "fabrication.strain_layer.width_mm": 70.0, "fabrication.printer.nozzle_mm": 0.4,
    "fabrication.printer.resolution_mm": 0.01, "fabrication.limits.max_triangles": 5_000_000,
    "fabrication.limits.max_memory_mb": 1024.0,
    "fabrication.limits.max_schedule_samples": 1_000_000,
    "fabrication.limits.max_channels_per_network": 256,
}


def leaves(data: dict[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    for k, v in data.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from leaves(v, key)
        else:
            yield key, v


def get(data: dict[str, Any], key: str) -> Any:
    node: Any = data
    for part in key.split("."):
        node = node[part]
    return node


def put(data: dict[str, Any], key: str, value: Any, delete: bool = False) -> dict[str, Any]:
    out = copy.deepcopy(data)
    *path, last = key.split(".")
    node = out
    for part in path:
        node = node.setdefault(part, {})
    if delete:
        node.pop(last, None)
    else:
        node[last] = value
    return out


def _nested(depth: int) -> Any:
    v: Any = 1.0
    for _ in range(depth):
        v = [v]
    return v


# mutations that often give a valid design (a full `check`, ~0.7 s): sampled per field;
# the others (types, NaN, strings, nesting) are refused at once and all run
VALUE_MUTATIONS = {"int_one", "int_zero", "zero", "negative", "huge", "tiny", "denormal",
                   "floor", "near_floor", "scale_up", "scale_down", "nudge", "remove",
                   "float_for_int", "int_plus", "other_word", "bad_item", "empty_array"}


def mutations(value: Any, rng: random.Random) -> list[tuple[str, Any]]:
    """(name, new value) for one field; ``...`` as the value means: delete the key."""
    num = value if isinstance(value, (int, float)) and not isinstance(value, bool) else 1.0
    out: list[tuple[str, Any]] = [
        ("str_number", str(num)), ("str_padded", f" {num} "), ("str_underscore", "2_80"),
        ("bool_true", True), ("bool_false", False), ("int_one", 1), ("int_zero", 0),
        ("zero", 0.0), ("negative", -abs(num) - 1.0), ("huge", 1e300), ("huge_int", 2**63 - 1),
        ("tiny", 1e-300), ("denormal", 5e-324), ("floor", 1e-3), ("near_floor", 1.0001e-3), ("nan", math.nan), ("inf", math.inf),
        ("neg_inf", -math.inf), ("empty_str", ""), ("long_str", "x" * rng.randint(1000, 200_000)),
        ("unicode", "\u00fc\u2713\u202e\u0000"[: rng.randint(1, 3)]), ("list", [value]),
        ("table", {"value": value}), ("nested", _nested(rng.randint(2, 6))),
        ("scale_up", num * rng.choice((10.0, 1000.0, 1e6))),
        ("scale_down", num / rng.choice((10.0, 1000.0, 1e6))),
        ("nudge", num * (1.0 + rng.choice((-1, 1)) * 1e-12)), ("remove", ...),
    ]
    if isinstance(value, int) and not isinstance(value, bool):
        out += [("float_for_int", float(value)), ("int_plus", value + rng.randint(1, 5000))]
    if isinstance(value, str):
        out += [("other_word", rng.choice(("yes", "Forward", "stl ", "none", "circle")))]
    if isinstance(value, list):
        out += [("huge_array", ["stl"] * rng.randint(4, 100_000)), ("bad_item", ["stl", "obj"]),
                ("empty_array", [])]
    return out


def file_garbage(rng: random.Random) -> list[tuple[str, bytes]]:
    """(name, bytes) of whole design files that are not designs (or odd but fine ones)."""
    good = (TEMPLATES / "precurved.toml").read_bytes()
    cases = [
        ("empty", b""), ("random_bytes", bytes(rng.getrandbits(8) for _ in range(4096))),
        ("bom", b"\xef\xbb\xbf" + good), ("crlf", good.replace(b"\n", b"\r\n")),
        ("nul", good[:200] + b"\x00" + good[200:]), ("latin1", good + "# \u00e9\n".encode("latin-1")),
        ("deep_array", b"a = " + b"[" * 600 + b"]" * 600 + b"\n"),
        ("deep_table", b"a = " + b"{b = " * 300 + b"1" + b"}" * 300 + b"\n"),
        ("duplicate_key", good + b"\nname = \"again\"\n"),
        ("huge_file", good + b"#" * 2_000_000),
        ("long_line", b"name = \"" + b"y" * 500_000 + b"\"\n"),
        ("only_comment", b"# nothing\n"), ("array_root", b"[[body]]\nx = 1\n"),
        ("utf16", good.decode().encode("utf-16")),
    ]
    for i in range(6):
        cut = rng.randint(1, len(good) - 1)
        cases.append((f"truncated_{i}", good[:cut]))
    for i in range(4):
        pos = rng.randint(0, len(good) - 1)
        cases.append((f"flipped_{i}", good[:pos] + bytes([good[pos] ^ 0xFF]) + good[pos + 1:]))
    return cases
