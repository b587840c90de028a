"""Mesa as the oracle: render the same draw as parvo with a real OpenGL implementation.

Mesa's ``llvmpipe`` and ``softpipe`` Gallium drivers are complete OpenGL implementations that run
on the CPU. Through `moderngl <https://moderngl.readthedocs.io>`_ and EGL (no display needed) this
module renders a draw given in parvo's terms -- clip-space positions, varyings, a GLSL fragment
shader, textures and per-fragment state -- and returns the framebuffer, so tests and benchmarks
can compare parvo's images with GL's. How far llvmpipe and softpipe differ on a case is the
tolerance for that case (see ``DESIGN.md``).

moderngl is an optional dependency (``pip install parvo[mesa]``) and needs the Mesa EGL drivers
(Debian/Ubuntu: ``apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1``). Nothing here
imports it in this process: Mesa picks its Gallium driver from environment variables when the EGL
display starts, so the GL work runs in a Python subprocess per driver with those variables set
(``GALLIUM_DRIVER``, ``LIBGL_ALWAYS_SOFTWARE=1``, ``EGL_PLATFORM=surfaceless`` and glvnd pinned to
Mesa's EGL vendor). Inputs are validated here, in the caller's process, and turned into a plain
"plan" of arrays and GL enums, passed through a temporary pickle file; the child only executes
the plan (see ``_CHILD_SCRIPT``) in a fresh GL context and pickles the result back.

By default the subprocess for each driver stays alive and serves render after render (starting
Python, NumPy, moderngl and EGL costs ~0.2 s, a render of a small case ~10 ms); it is restarted
when the environment changes or it dies, and stopped by :func:`shutdown` or at exit. Set
``parvo.mesa.REUSE_PROCESSES = False`` or ``PARVO_MESA_FRESH_PROCESS=1`` for one fresh
subprocess per render. ``TIMEOUT_S`` bounds each render.

Conventions are parvo's: arrays float32 with channels last, images top row first (the readback
is flipped from GL's bottom-first rows, texture levels are flipped to GL's bottom-first rows on
upload, so texture coordinate t = 0 is the image's bottom row), GL's lower-case names for state.

The generated vertex shader is ``gl_Position = position;`` plus one pass-through per varying::

    #version 330 core
    in vec4 parvo_position;
    in vec3 parvo_a_color;
    flat out vec3 color;
    void main() { gl_Position = parvo_position; color = parvo_a_color; }

and the fragment shader is ``#version 330 core``, the matching ``in`` declarations, then the
caller's ``fragment_glsl`` (which declares ``out vec4 frag_color;``, any uniforms and samplers,
and ``main``), with ``#line 1`` so GLSL error messages give the caller's line numbers.
"""

from __future__ import annotations

import atexit
import functools
import math
import os
import pickle
import re
import select
import subprocess
import sys
import tempfile
import threading
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from parvo.errors import ParvoError, ShaderError, ShapeError, StateError

__all__ = [
    "MesaError",
    "MesaUnavailable",
    "DRIVERS",
    "available",
    "why_unavailable",
    "render",
    "render_both",
    "shutdown",
]

DRIVERS = ("llvmpipe", "softpipe")

#: Seconds a render subprocess may take before it is killed.
TIMEOUT_S = 120.0

_INSTALL_HINT = (
    "install the Mesa EGL drivers (Debian/Ubuntu: "
    "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)"
)
_MESA_EGL_VENDOR = "/usr/share/glvnd/egl_vendor.d/50_mesa.json"


class MesaError(ParvoError, RuntimeError):
    """Rendering with Mesa failed for a reason other than bad input (a crash, a timeout, ...)."""


class MesaUnavailable(MesaError):
    """moderngl is not installed, or no Mesa EGL driver could be started."""


# ---------------------------------------------------------------------------------------------
# GL names -> enums (OpenGL 4.6 core, tables 17.1/17.2 for blending, 8.19/8.20 for textures)

_DEPTH_FUNCS = {  # moderngl's spelling of glDepthFunc
    "never": "0",
    "less": "<",
    "equal": "==",
    "lequal": "<=",
    "greater": ">",
    "notequal": "!=",
    "gequal": ">=",
    "always": "1",
}
_CULL_FACES = ("back", "front", "front_and_back")
_FRONT_FACES = ("ccw", "cw")
_BLEND_FACTORS = {
    "zero": 0,
    "one": 1,
    "src_color": 0x0300,
    "one_minus_src_color": 0x0301,
    "src_alpha": 0x0302,
    "one_minus_src_alpha": 0x0303,
    "dst_alpha": 0x0304,
    "one_minus_dst_alpha": 0x0305,
    "dst_color": 0x0306,
    "one_minus_dst_color": 0x0307,
    "src_alpha_saturate": 0x0308,
    "constant_color": 0x8001,
    "one_minus_constant_color": 0x8002,
    "constant_alpha": 0x8003,
    "one_minus_constant_alpha": 0x8004,
}
_BLEND_EQUATIONS = {
    "func_add": 0x8006,
    "min": 0x8007,
    "max": 0x8008,
    "func_subtract": 0x800A,
    "func_reverse_subtract": 0x800B,
}
_BLEND_KEYS = (
    "src_rgb", "dst_rgb", "src_alpha", "dst_alpha", "equation_rgb", "equation_alpha", "color",
    "src", "dst", "equation",
)
_MAG_FILTERS = {"nearest": 0x2600, "linear": 0x2601}
_MIN_FILTERS = {
    "nearest": 0x2600,
    "linear": 0x2601,
    "nearest_mipmap_nearest": 0x2700,
    "linear_mipmap_nearest": 0x2701,
    "nearest_mipmap_linear": 0x2702,
    "linear_mipmap_linear": 0x2703,
}
_WRAPS = {
    "repeat": 0x2901,
    "clamp_to_edge": 0x812F,
    "clamp_to_border": 0x812D,
    "mirrored_repeat": 0x8370,
    "mirror_clamp_to_edge": 0x8743,
}
_TEXTURE_KEYS = (
    "levels", "dtype", "min_filter", "mag_filter", "wrap_s", "wrap_t", "border_color",
    "lod_bias", "min_lod", "max_lod", "base_level", "max_level", "max_anisotropy",
    "generate_mipmaps",
)
_QUALIFIERS = ("smooth", "flat", "noperspective")
_GLSL_TYPES = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

_DRAW_KEYS = (
    "positions", "varyings", "indices", "fragment_glsl", "uniforms", "textures",
    "depth_test", "depth_mask", "cull_face", "front_face", "blend", "color_mask",
)


# ---------------------------------------------------------------------------------------------
# Public API


def render(
    driver: str,
    width: int,
    height: int,
    positions: Any = None,
    *,
    varyings: Mapping[str, Any] | None = None,
    indices: Any = None,
    fragment_glsl: str,
    uniforms: Mapping[str, Any] | None = None,
    textures: Mapping[str, Mapping[str, Any]] | None = None,
    depth_test: str | None = None,
    depth_mask: bool = True,
    cull_face: str | None = None,
    front_face: str = "ccw",
    blend: Mapping[str, Any] | None = None,
    color_mask: Sequence[bool] = (True, True, True, True),
    clear_color: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
    clear_depth: float = 1.0,
    draws: Sequence[Mapping[str, Any]] | None = None,
) -> dict:
    """Render triangles with Mesa's ``driver`` ("llvmpipe" or "softpipe") and read them back.

    ``positions`` (N, 4) are clip coordinates, fed straight to ``gl_Position``. ``varyings`` maps
    a GLSL name to ``(array (N, k), qualifier)`` with k in 1..4 and qualifier "smooth", "flat" or
    "noperspective" (a bare array means smooth). ``indices`` is (T, 3) or flat, or None for
    non-indexed triangles. ``fragment_glsl`` is the fragment shader after the ``#version`` line
    and the varyings' ``in`` declarations; it writes ``out vec4 frag_color``. ``uniforms`` are
    set where the linked program has them (matrices given as NumPy arrays in math layout, (C, R)
    -> written column-major). ``textures`` maps a sampler name to a dict with ``levels`` (list of
    (H, W, C) arrays, level 0 first, top row first), ``dtype`` (uint8 or float32), ``min_filter``,
    ``mag_filter``, ``wrap_s``, ``wrap_t``, ``border_color``, ``lod_bias``, ``min_lod``,
    ``max_lod``, ``base_level``, ``max_level``, ``max_anisotropy``, ``generate_mipmaps``.

    Per-fragment state: ``depth_test`` (None = disabled, which in GL also means depth is not
    written, or a depth function name), ``depth_mask``, ``cull_face`` (None = disabled),
    ``front_face``, ``blend`` (None = disabled, or a dict of ``src_rgb``, ``dst_rgb``,
    ``src_alpha``, ``dst_alpha``, ``equation_rgb``, ``equation_alpha``, ``color``; ``src``,
    ``dst`` and ``equation`` set both parts), ``color_mask``.

    ``draws``, if given, is a list of dicts of the keys above (positions, varyings, indices,
    fragment_glsl, uniforms, textures and the state keys) drawn in order into the same
    framebuffer; keys a draw leaves out come from the top-level arguments.

    The framebuffer is RGBA8 colour and 24-bit depth, single-sampled, with a full-size viewport,
    cleared to ``clear_color`` and ``clear_depth`` (with all masks on) before the first draw.
    Returns ``dict(color=(H, W, 4) uint8, depth=(H, W) float32, renderer=str, version=str,
    seconds=float)``, images top row first; ``seconds`` is the wall time in the GL process from
    the first draw call through ``glFinish`` (no process start, context, upload or readback;
    llvmpipe compiles shaders at the first draw, so that is included).
    """
    plan = _build_plan(
        driver, width, height, positions, varyings=varyings, indices=indices,
        fragment_glsl=fragment_glsl, uniforms=uniforms, textures=textures,
        depth_test=depth_test, depth_mask=depth_mask, cull_face=cull_face,
        front_face=front_face, blend=blend, color_mask=color_mask, clear_color=clear_color,
        clear_depth=clear_depth, draws=draws,
    )
    _require_moderngl()
    return _finish(_start(plan))


def render_both(width: int, height: int, positions: Any = None, **kwargs: Any) -> dict:
    """:func:`render` with both drivers at once (two concurrent subprocesses).

    Takes :func:`render`'s arguments except ``driver``; returns
    ``{"llvmpipe": result, "softpipe": result}``.
    """
    if "driver" in kwargs:
        raise StateError("render_both: takes no 'driver' argument; it renders with both "
                         f"{DRIVERS}")
    plans = {d: _build_plan(d, width, height, positions, **kwargs) for d in DRIVERS}
    _require_moderngl()
    jobs = {}
    try:
        for d, plan in plans.items():
            jobs[d] = _start(plan)
    except BaseException:
        for job in jobs.values():
            _abandon(job)
        raise
    results, first_error = {}, None
    for d, job in jobs.items():
        try:
            results[d] = _finish(job)
        except BaseException as e:  # finish the other one before raising
            first_error = first_error or e
    if first_error is not None:
        raise first_error
    return results


def available(driver: str | None = None) -> bool:
    """Whether moderngl and Mesa's EGL drivers work here (cached).

    ``driver`` None asks for both llvmpipe and softpipe; a driver name asks for that one.
    """
    return why_unavailable(driver) is None


def why_unavailable(driver: str | None = None) -> str | None:
    """Why :func:`available` is False (a message naming what is missing), or None if it works."""
    drivers = DRIVERS if driver is None else (_check_driver(driver),)
    probes = _probes()
    reasons = [probes[d] for d in drivers if probes[d] is not None]
    return "; ".join(reasons) if reasons else None


# ---------------------------------------------------------------------------------------------
# Probing and subprocesses


@functools.cache
def _probes() -> dict:
    """driver -> None if a context with that driver starts, else the reason (both at once)."""
    try:
        _require_moderngl()
    except MesaUnavailable as e:
        return {d: str(e) for d in DRIVERS}
    jobs, out = {}, {}
    for d in DRIVERS:
        try:
            jobs[d] = _start({"probe": True, "driver": d})
        except MesaError as e:
            out[d] = str(e)
    for d, job in jobs.items():
        try:
            _finish(job)
            out[d] = None
        except MesaError as e:
            out[d] = str(e)
    return out


def _require_moderngl() -> None:
    import importlib.util

    if importlib.util.find_spec("moderngl") is None:
        raise MesaUnavailable(
            "parvo.mesa: moderngl is not installed (pip install 'parvo[mesa]' or "
            "pip install moderngl), and Mesa's EGL drivers are needed too: " + _INSTALL_HINT
        )


def _child_env(driver: str) -> dict:
    env = dict(os.environ)
    env["EGL_PLATFORM"] = "surfaceless"
    env["GALLIUM_DRIVER"] = driver
    env["LIBGL_ALWAYS_SOFTWARE"] = "1"
    # glvnd: pick Mesa's EGL, not a GPU vendor's (an NVIDIA libEGL would ignore GALLIUM_DRIVER).
    if "__EGL_VENDOR_LIBRARY_FILENAMES" not in env and os.path.exists(_MESA_EGL_VENDOR):
        env["__EGL_VENDOR_LIBRARY_FILENAMES"] = _MESA_EGL_VENDOR
    return env


class _Worker:
    """A long-lived GL subprocess for one driver (and one environment), serving plans in turn.

    Starting Python, NumPy, moderngl and EGL costs ~0.2 s; a worker pays it once. Each plan still
    gets a fresh GL context (released after the readback), so no GL state carries over.
    """

    def __init__(self, driver: str, env: dict):
        self.driver = driver
        self.pid = os.getpid()  # a fork must not talk to its parent's worker
        self.lock = threading.Lock()
        self.log = tempfile.TemporaryFile()
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", _CHILD_SCRIPT, "--serve"], env=env,
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log,
            )
        except OSError as e:
            self.log.close()
            raise MesaUnavailable(f"parvo.mesa: could not start {sys.executable!r}: {e}") from e

    def alive(self) -> bool:
        return self.pid == os.getpid() and self.proc.poll() is None

    def send(self, in_path: str, out_path: str) -> None:
        try:
            self.proc.stdin.write(f"{in_path}\t{out_path}\n".encode())
            self.proc.stdin.flush()
        except OSError as e:
            self.stop()
            raise MesaError(f"parvo.mesa: the {self.driver} worker is gone ({e}); "
                            f"its log:\n{self.log_tail()}") from None

    def wait(self, timeout: float) -> None:
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        if not ready:
            self.stop(kill=True)
            raise MesaError(f"parvo.mesa: the {self.driver} render took longer than "
                            f"{timeout:g} s and was stopped (parvo.mesa.TIMEOUT_S sets the limit)")
        if self.proc.stdout.readline() != b"done\n":
            self.stop()
            raise MesaError(f"parvo.mesa: the {self.driver} worker died (exit status "
                            f"{self.proc.returncode}); its log:\n{self.log_tail()}")

    def log_tail(self) -> str:
        try:
            self.log.seek(0)
            return self.log.read().decode(errors="replace").strip()[-4000:]
        except (OSError, ValueError):
            return ""

    def stop(self, kill: bool = False) -> None:
        if self.pid != os.getpid():
            return
        if kill and self.proc.poll() is None:
            self.proc.kill()
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=2)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdin, self.proc.stdout, self.log):
            try:
                f.close()
            except OSError:
                pass


_workers: dict[str, tuple[tuple, _Worker]] = {}
_workers_lock = threading.Lock()

#: Whether renders reuse one long-lived subprocess per driver (fast) or start a fresh one each
#: time. Environment variable PARVO_MESA_FRESH_PROCESS=1 also asks for fresh ones.
REUSE_PROCESSES = True


def shutdown() -> None:
    """Stop the worker subprocesses (they also stop when this process exits)."""
    with _workers_lock:
        workers = [w for _, w in _workers.values()]
        _workers.clear()
    for w in workers:
        with w.lock:
            w.stop()


atexit.register(shutdown)


_VOLATILE_ENV = ("PYTEST_CURRENT_TEST",)  # changes on every test, irrelevant to GL


def _worker(driver: str, env: dict) -> _Worker:
    # A worker keeps the environment it started with; start another when it changes.
    key = tuple(sorted((k, v) for k, v in env.items() if k not in _VOLATILE_ENV))
    with _workers_lock:
        old = _workers.get(driver)
        if old is not None and old[0] == key and old[1].alive():
            return old[1]
        worker = _Worker(driver, env)
        _workers[driver] = (key, worker)
    if old is not None:  # environment changed or worker died: retire the old one
        with old[1].lock:
            old[1].stop()
    return worker


class _Job:
    def __init__(self, driver, tmp, out_path, proc=None, worker=None):
        self.driver, self.tmp, self.out_path = driver, tmp, out_path
        self.proc, self.worker = proc, worker


def _start(plan: dict) -> _Job:
    tmp = tempfile.TemporaryDirectory(prefix="parvo-mesa-")
    in_path = os.path.join(tmp.name, "plan.pickle")
    out_path = os.path.join(tmp.name, "result.pickle")
    try:
        with open(in_path, "wb") as f:
            pickle.dump(plan, f, protocol=pickle.HIGHEST_PROTOCOL)
        env = _child_env(plan["driver"])
        if REUSE_PROCESSES and os.environ.get("PARVO_MESA_FRESH_PROCESS") != "1":
            for attempt in range(3):  # another thread may retire the worker we got
                worker = _worker(plan["driver"], env)
                worker.lock.acquire()
                if worker.alive():
                    break
                worker.lock.release()
            else:
                raise MesaError(f"parvo.mesa: the {plan['driver']} worker keeps dying; its "
                                f"log:\n{worker.log_tail()}")
            try:
                worker.send(in_path, out_path)
            except BaseException:
                worker.lock.release()
                raise
            return _Job(plan["driver"], tmp, out_path, worker=worker)
        try:
            proc = subprocess.Popen(
                [sys.executable, "-c", _CHILD_SCRIPT, in_path, out_path], env=env,
                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            )
        except OSError as e:
            raise MesaUnavailable(f"parvo.mesa: could not start {sys.executable!r}: {e}") from e
    except BaseException:
        tmp.cleanup()
        raise
    return _Job(plan["driver"], tmp, out_path, proc=proc)


def _abandon(job: _Job) -> None:
    try:
        _finish(job)
    except Exception:
        pass


def _finish(job: _Job) -> dict:
    try:
        if job.worker is not None:
            try:
                job.worker.wait(TIMEOUT_S)
            finally:
                job.worker.lock.release()
        else:
            try:
                output, _ = job.proc.communicate(timeout=TIMEOUT_S)
            except subprocess.TimeoutExpired:
                job.proc.kill()
                job.proc.communicate()
                raise MesaError(
                    f"parvo.mesa: the {job.driver} render took longer than {TIMEOUT_S:g} s and "
                    "was stopped (parvo.mesa.TIMEOUT_S sets the limit)"
                ) from None
            if not os.path.exists(job.out_path):
                text = output.decode(errors="replace").strip()
                raise MesaError(
                    f"parvo.mesa: the {job.driver} subprocess exited with status "
                    f"{job.proc.returncode} without a result; its output:\n{text[-4000:]}"
                )
        with open(job.out_path, "rb") as f:
            payload = pickle.load(f)
    finally:
        job.tmp.cleanup()
    if "error" in payload:
        kind, message = payload["error"]
        raise _ERROR_KINDS.get(kind, MesaError)(f"parvo.mesa ({job.driver}): {message}")
    return payload["ok"]


_ERROR_KINDS = {
    "unavailable": MesaUnavailable,
    "shader": ShaderError,
    "shape": ShapeError,
    "state": StateError,
    "notimplemented": NotImplementedError,
    "internal": MesaError,
}


# ---------------------------------------------------------------------------------------------
# Validation: arguments -> plan


def _check_driver(driver: Any) -> str:
    if driver not in DRIVERS:
        raise StateError(f"parvo.mesa: driver must be one of {DRIVERS}, got {driver!r}")
    return driver


def _choice(what: str, value: Any, table) -> Any:
    if not isinstance(value, str) or value not in table:
        raise StateError(
            f"parvo.mesa: {what} must be one of {sorted(table)}, got {value!r}"
        )
    return table[value] if isinstance(table, Mapping) else value


def _floats(what: str, value: Any, n: int) -> tuple:
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.size != n or not np.all(np.isfinite(arr)):
        raise StateError(f"parvo.mesa: {what} must be {n} finite numbers, got {value!r}")
    return tuple(float(x) for x in arr)


def _number(what: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or math.isnan(float(value)):
        raise StateError(f"parvo.mesa: {what} must be a number, got {value!r}")
    return float(value)


def _integer(what: str, value: Any, minimum: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise StateError(f"parvo.mesa: {what} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _positions(value: Any, where: str) -> np.ndarray:
    if value is None:
        raise ShapeError(f"parvo.mesa: {where}positions are missing; give an (N, 4) array of "
                         "clip coordinates")
    try:
        arr = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError) as e:
        raise ShapeError(f"parvo.mesa: {where}positions must be an (N, 4) float array: {e}")
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ShapeError(f"parvo.mesa: {where}positions must have shape (N, 4) (clip x, y, z, "
                         f"w), got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def _varyings(value: Any, n: int, where: str) -> list:
    if value is None:
        return []
    if not isinstance(value, Mapping):
        raise ShapeError(f"parvo.mesa: {where}varyings must be a dict name -> (array, "
                         f"qualifier), got {type(value).__name__}")
    out = []
    for name, spec in value.items():
        if not isinstance(name, str) or not _IDENT.match(name) or name.startswith(
                ("gl_", "parvo_")) or "__" in name:
            raise StateError(f"parvo.mesa: {where}varying name {name!r} is not a usable GLSL "
                             "identifier (letters, digits, _; not starting with gl_ or parvo_, "
                             "no __)")
        if isinstance(spec, tuple) and len(spec) == 2 and isinstance(spec[1], str):
            data, qualifier = spec
        else:
            data, qualifier = spec, "smooth"
        qualifier = _choice(f"{where}varying {name!r} qualifier", qualifier, _QUALIFIERS)
        try:
            arr = np.asarray(data, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise ShapeError(f"parvo.mesa: {where}varying {name!r} must be an (N, k) float "
                             f"array: {e}")
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[0] != n or not 1 <= arr.shape[1] <= 4:
            raise ShapeError(f"parvo.mesa: {where}varying {name!r} must have shape (N, k) with "
                             f"N = {n} (one row per position) and k in 1..4, got {arr.shape}")
        out.append((name, qualifier, np.ascontiguousarray(arr)))
    return out


def _indices(value: Any, n: int, where: str) -> np.ndarray | None:
    if value is None:
        if n % 3:
            raise ShapeError(f"parvo.mesa: {where}non-indexed triangles need a multiple of 3 "
                             f"positions, got {n}")
        return None
    arr = np.asarray(value)
    if arr.size == 0:
        return np.zeros(0, np.uint32)
    if not np.issubdtype(arr.dtype, np.integer):
        raise ShapeError(f"parvo.mesa: {where}indices must be integers, got dtype {arr.dtype}")
    if not (arr.ndim == 1 and arr.size % 3 == 0) and not (arr.ndim == 2 and arr.shape[1] == 3):
        raise ShapeError(f"parvo.mesa: {where}indices must have shape (T, 3) or (3T,), got "
                         f"{arr.shape}")
    if arr.min() < 0 or arr.max() >= n:
        raise ShapeError(f"parvo.mesa: {where}indices must lie in [0, {n}), got "
                         f"[{arr.min()}, {arr.max()}]")
    return np.ascontiguousarray(arr.reshape(-1), dtype=np.uint32)


def _shaders(varyings: list, fragment_glsl: Any, where: str) -> tuple:
    if not isinstance(fragment_glsl, str) or not fragment_glsl.strip():
        raise ShaderError(f"parvo.mesa: {where}fragment_glsl must be GLSL source text (after "
                          "the #version line) declaring 'out vec4 frag_color;' and main()")
    version, body, first_line = "#version 330 core", fragment_glsl, 1
    lines = fragment_glsl.split("\n")
    for i, line in enumerate(lines):
        if line.strip():
            if line.strip().startswith("#version"):
                version, body, first_line = line.strip(), "\n".join(lines[i + 1:]), i + 2
            break
    vs = [version, "in vec4 parvo_position;"]
    fs = [version]
    assign = []
    for name, qualifier, arr in varyings:
        glsl_type = _GLSL_TYPES[arr.shape[1]]
        q = "" if qualifier == "smooth" else qualifier + " "
        vs.append(f"in {glsl_type} parvo_a_{name};")
        vs.append(f"{q}out {glsl_type} {name};")
        fs.append(f"{q}in {glsl_type} {name};")
        assign.append(f"    {name} = parvo_a_{name};")
    vs += ["void main() {", "    gl_Position = parvo_position;", *assign, "}", ""]
    fs += [f"#line {first_line}", body]
    return "\n".join(vs), "\n".join(fs)


def _uniforms(value: Any, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise StateError(f"parvo.mesa: {where}uniforms must be a dict name -> value")
    out = {}
    for name, v in value.items():
        try:
            arr = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise StateError(f"parvo.mesa: {where}uniform {name!r} must be a number or an array "
                             f"of numbers, got {v!r}") from None
        out[name] = arr
    return out


def _texture(name: str, spec: Any, where: str) -> dict:
    what = f"{where}texture {name!r}"
    if not isinstance(spec, Mapping):
        raise StateError(f"parvo.mesa: {what} must be a dict with keys {_TEXTURE_KEYS}")
    unknown = set(spec) - set(_TEXTURE_KEYS)
    if unknown:
        raise StateError(f"parvo.mesa: {what} has unknown keys {sorted(unknown)}; accepted: "
                         f"{_TEXTURE_KEYS}")
    levels = spec.get("levels")
    if isinstance(levels, np.ndarray) and levels.ndim in (2, 3):
        levels = [levels]
    if not isinstance(levels, Sequence) or isinstance(levels, str) or len(levels) == 0:
        raise ShapeError(f"parvo.mesa: {what}: levels must be a non-empty list of (H, W, C) "
                         "arrays, level 0 first")
    dtype = spec.get("dtype")
    if dtype is not None:
        try:
            dtype = np.dtype(dtype)
        except TypeError:
            dtype = None
        if dtype not in (np.dtype(np.uint8), np.dtype(np.float32)):
            raise StateError(f"parvo.mesa: {what}: dtype must be uint8 or float32, got "
                             f"{spec.get('dtype')!r}")
    arrays = []
    for i, level in enumerate(levels):
        arr = np.asarray(level)
        if arr.ndim == 2:
            arr = arr[:, :, None]
        if arr.ndim != 3 or not 1 <= arr.shape[2] <= 4 or arr.shape[0] < 1 or arr.shape[1] < 1:
            raise ShapeError(f"parvo.mesa: {what}: level {i} must have shape (H, W, C) with C "
                             f"in 1..4, got {arr.shape}")
        if dtype is None:
            dtype = np.dtype(np.uint8) if arr.dtype == np.uint8 else np.dtype(np.float32)
        if dtype == np.uint8 and arr.dtype != np.uint8:
            raise ShapeError(f"parvo.mesa: {what}: dtype uint8 needs uint8 levels, level {i} is "
                             f"{arr.dtype}")
        if dtype == np.float32 and not (np.issubdtype(arr.dtype, np.floating)):
            raise ShapeError(f"parvo.mesa: {what}: dtype float32 needs float levels, level {i} "
                             f"is {arr.dtype}")
        arrays.append(np.ascontiguousarray(arr[::-1], dtype=dtype))  # top-first -> GL bottom-first
    h0, w0, c = arrays[0].shape
    for i, arr in enumerate(arrays):
        expect = (max(1, h0 >> i), max(1, w0 >> i), c)
        if arr.shape != expect:
            raise ShapeError(f"parvo.mesa: {what}: level {i} must have shape {expect} (level i "
                             f"is max(1, floor(size / 2^i)), same channels), got {arr.shape}")
    most = max(h0, w0).bit_length()  # floor(log2(max(w, h))) + 1 (§8.14.3)
    if len(arrays) > most:
        raise ShapeError(f"parvo.mesa: {what}: {len(arrays)} levels given, a {w0}x{h0} texture "
                         f"has at most {most}")
    generate = bool(spec.get("generate_mipmaps", False))
    if generate and len(arrays) > 1:
        raise StateError(f"parvo.mesa: {what}: give either several levels or "
                         "generate_mipmaps=True, not both")
    base_level = _integer(f"{what}: base_level", spec.get("base_level", 0))
    if base_level >= len(arrays):
        raise StateError(f"parvo.mesa: {what}: base_level {base_level} has no image: "
                         f"{len(arrays)} level(s) given (levels[i] is level i)")
    max_level = spec.get("max_level")
    if max_level is None:
        # User levels: stop at the last level given, so the texture is complete (§8.17).
        max_level = 1000 if generate else len(arrays) - 1
    max_level = _integer(f"{what}: max_level", max_level)
    max_aniso = _number(f"{what}: max_anisotropy", spec.get("max_anisotropy", 1.0))
    if max_aniso < 1.0:
        raise StateError(f"parvo.mesa: {what}: max_anisotropy must be >= 1, got {max_aniso}")
    return dict(
        levels=arrays,
        dtype="f1" if dtype == np.uint8 else "f4",
        min_filter=_choice(f"{what}: min_filter", spec.get("min_filter", "nearest_mipmap_linear"),
                           _MIN_FILTERS),
        mag_filter=_choice(f"{what}: mag_filter", spec.get("mag_filter", "linear"), _MAG_FILTERS),
        wrap_s=_choice(f"{what}: wrap_s", spec.get("wrap_s", "repeat"), _WRAPS),
        wrap_t=_choice(f"{what}: wrap_t", spec.get("wrap_t", "repeat"), _WRAPS),
        border_color=_floats(f"{what}: border_color", spec.get("border_color", (0, 0, 0, 0)), 4),
        lod_bias=_number(f"{what}: lod_bias", spec.get("lod_bias", 0.0)),
        min_lod=_number(f"{what}: min_lod", spec.get("min_lod", -1000.0)),
        max_lod=_number(f"{what}: max_lod", spec.get("max_lod", 1000.0)),
        base_level=base_level,
        max_level=max_level,
        max_anisotropy=max_aniso,
        generate_mipmaps=generate,
    )


def _blend(value: Any, where: str) -> dict | None:
    if value is None or value is False:
        return None
    if not isinstance(value, Mapping):
        raise StateError(f"parvo.mesa: {where}blend must be None or a dict with keys "
                         f"{_BLEND_KEYS}, got {value!r}")
    unknown = set(value) - set(_BLEND_KEYS)
    if unknown:
        raise StateError(f"parvo.mesa: {where}blend has unknown keys {sorted(unknown)}; "
                         f"accepted: {_BLEND_KEYS}")
    src = value.get("src", "one")
    dst = value.get("dst", "zero")
    eq = value.get("equation", "func_add")
    src_rgb, dst_rgb = value.get("src_rgb", src), value.get("dst_rgb", dst)
    factors = (
        _choice(f"{where}blend src_rgb", src_rgb, _BLEND_FACTORS),
        _choice(f"{where}blend dst_rgb", dst_rgb, _BLEND_FACTORS),
        _choice(f"{where}blend src_alpha", value.get("src_alpha", src_rgb), _BLEND_FACTORS),
        _choice(f"{where}blend dst_alpha", value.get("dst_alpha", dst_rgb), _BLEND_FACTORS),
    )
    eq_rgb = value.get("equation_rgb", eq)
    equations = (
        _choice(f"{where}blend equation_rgb", eq_rgb, _BLEND_EQUATIONS),
        _choice(f"{where}blend equation_alpha", value.get("equation_alpha", eq_rgb),
                _BLEND_EQUATIONS),
    )
    color = _floats(f"{where}blend color", value.get("color", (0, 0, 0, 0)), 4)
    return dict(func=factors, equation=equations, color=color)


def _bools(what: str, value: Any, n: int) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        items = ()
    if len(items) != n or not all(isinstance(b, (bool, np.bool_)) for b in items):
        raise StateError(f"parvo.mesa: {what} must be {n} bools, got {value!r}")
    return tuple(bool(b) for b in items)


def _build_plan(driver, width, height, positions=None, *, fragment_glsl, varyings=None,
                indices=None, uniforms=None, textures=None, depth_test=None, depth_mask=True,
                cull_face=None, front_face="ccw", blend=None,
                color_mask=(True, True, True, True), clear_color=(0.0, 0.0, 0.0, 0.0),
                clear_depth=1.0, draws=None) -> dict:
    driver = _check_driver(driver)
    width = _integer("width", width, 1)
    height = _integer("height", height, 1)
    if width > 16384 or height > 16384:
        raise StateError(f"parvo.mesa: width and height must be at most 16384, got "
                         f"{width}x{height}")
    clear_color = _floats("clear_color", clear_color, 4)
    clear_depth = _number("clear_depth", clear_depth)
    defaults = dict(
        positions=positions, varyings=varyings, indices=indices, fragment_glsl=fragment_glsl,
        uniforms=uniforms, textures=textures, depth_test=depth_test, depth_mask=depth_mask,
        cull_face=cull_face, front_face=front_face, blend=blend, color_mask=color_mask,
    )
    if draws is None:
        draw_specs = [defaults]
    else:
        if isinstance(draws, Mapping) or not isinstance(draws, Sequence):
            raise StateError("parvo.mesa: draws must be a list of dicts")
        draw_specs = []
        for i, d in enumerate(draws):
            if not isinstance(d, Mapping):
                raise StateError(f"parvo.mesa: draws[{i}] must be a dict, got "
                                 f"{type(d).__name__}")
            unknown = set(d) - set(_DRAW_KEYS)
            if unknown:
                raise StateError(f"parvo.mesa: draws[{i}] has unknown keys {sorted(unknown)}; "
                                 f"accepted: {_DRAW_KEYS}")
            draw_specs.append({**defaults, **d})

    programs: dict[tuple, int] = {}
    texture_list: list[dict] = []
    texture_ids: dict[tuple, int] = {}
    plan_draws = []
    for i, d in enumerate(draw_specs):
        where = f"draws[{i}]: " if draws is not None else ""
        pos = _positions(d["positions"], where)
        n = pos.shape[0]
        vary = _varyings(d["varyings"], n, where)
        idx = _indices(d["indices"], n, where)
        sources = _shaders(vary, d["fragment_glsl"], where)
        program = programs.setdefault(sources, len(programs))
        samplers = []
        tex_specs = d["textures"] or {}
        if not isinstance(tex_specs, Mapping):
            raise StateError(f"parvo.mesa: {where}textures must be a dict sampler name -> "
                             "texture dict")
        for name, spec in tex_specs.items():
            if not isinstance(name, str) or not _IDENT.match(name):
                raise StateError(f"parvo.mesa: {where}sampler name {name!r} is not a GLSL "
                                 "identifier")
            key = (name, id(spec))
            if key not in texture_ids:
                texture_ids[key] = len(texture_list)
                texture_list.append(_texture(name, spec, where))
            samplers.append((name, texture_ids[key]))
        depth = d["depth_test"]
        state = dict(
            depth_func=None if depth is None else _choice(f"{where}depth_test", depth,
                                                          _DEPTH_FUNCS),
            depth_mask=_bools(f"{where}depth_mask", (d["depth_mask"],), 1)[0],
            cull_face=None if d["cull_face"] is None else _choice(
                f"{where}cull_face", d["cull_face"], _CULL_FACES),
            front_face=_choice(f"{where}front_face", d["front_face"], _FRONT_FACES),
            blend=_blend(d["blend"], where),
            color_mask=_bools(f"{where}color_mask", d["color_mask"], 4),
        )
        plan_draws.append(dict(
            program=program, positions=pos,
            attributes=[(f"parvo_a_{name}", arr) for name, _, arr in vary],
            indices=idx, uniforms=_uniforms(d["uniforms"], where), samplers=samplers,
            state=state,
        ))
    return dict(
        driver=driver, width=width, height=height, clear_color=clear_color,
        clear_depth=clear_depth, programs=sorted(programs, key=programs.get),
        textures=texture_list, draws=plan_draws,
    )


# ---------------------------------------------------------------------------------------------
# The subprocess. Self-contained (numpy, moderngl, ctypes only; it does not import parvo), run
# as ``python -c _CHILD_SCRIPT plan.pickle result.pickle`` with the driver's environment set.

_CHILD_SCRIPT = r'''
import ctypes, ctypes.util, os, pickle, sys, time, traceback

INSTALL_HINT = ("install the Mesa EGL drivers (Debian/Ubuntu: "
                "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)")


class Fail(Exception):
    def __init__(self, kind, message):
        super().__init__(message)
        self.kind, self.message = kind, message


GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE0 = 0x84C0
GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T = 0x2802, 0x2803
GL_TEXTURE_BORDER_COLOR = 0x1004
GL_TEXTURE_LOD_BIAS = 0x8501
GL_TEXTURE_MIN_LOD, GL_TEXTURE_MAX_LOD = 0x813A, 0x813B
GL_TEXTURE_BASE_LEVEL, GL_TEXTURE_MAX_LEVEL = 0x813C, 0x813D
GL_DITHER = 0x0BD0
GL_REPEAT, GL_CLAMP_TO_EDGE = 0x2901, 0x812F
GL_ERRORS = {0x0500: "GL_INVALID_ENUM", 0x0501: "GL_INVALID_VALUE",
             0x0502: "GL_INVALID_OPERATION", 0x0505: "GL_OUT_OF_MEMORY"}
MATRIX_TYPES = {0x8B5A: (2, 2), 0x8B5B: (3, 3), 0x8B5C: (4, 4), 0x8B65: (2, 3), 0x8B66: (2, 4),
                0x8B67: (3, 2), 0x8B68: (3, 4), 0x8B69: (4, 2), 0x8B6A: (4, 3)}


class RawGL:
    """The few GL entry points moderngl does not wrap, through eglGetProcAddress."""

    def __init__(self):
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        egl = ctypes.CDLL(name)
        self._gpa = egl.eglGetProcAddress
        self._gpa.restype = ctypes.c_void_p
        self._gpa.argtypes = [ctypes.c_char_p]
        u, i, f = ctypes.c_uint, ctypes.c_int, ctypes.c_float
        self.glGetError = self._get("glGetError", u)
        self.glActiveTexture = self._get("glActiveTexture", None, u)
        self.glBindTexture = self._get("glBindTexture", None, u, u)
        self.glTexParameteri = self._get("glTexParameteri", None, u, u, i)
        self.glTexParameterf = self._get("glTexParameterf", None, u, u, f)
        self.glTexParameterfv = self._get("glTexParameterfv", None, u, u, ctypes.POINTER(f))
        self.glBlendColor = self._get("glBlendColor", None, f, f, f, f)
        self.glDisable = self._get("glDisable", None, u)

    def _get(self, name, restype, *argtypes):
        addr = self._gpa(name.encode())
        if not addr:
            raise Fail("notimplemented", f"eglGetProcAddress found no {name}")
        return ctypes.CFUNCTYPE(restype, *argtypes)(addr)

    def check(self, what):
        err = self.glGetError()
        if err:
            name = GL_ERRORS.get(err, hex(err))
            kind = "notimplemented" if err == 0x0500 else "internal"
            raise Fail(kind, f"the GL driver rejected {what} ({name})")


def make_context(driver):
    try:
        import moderngl
    except ImportError as e:
        raise Fail("unavailable", f"moderngl is not installed ({e}): pip install moderngl")
    seen = []
    for device in range(8):
        try:
            ctx = moderngl.create_standalone_context(backend="egl", require=330,
                                                     device_index=device)
        except Exception as e:
            if device == 0:
                raise Fail("unavailable", f"the EGL driver could not start ({e}); "
                           + INSTALL_HINT)
            break
        renderer = ctx.info["GL_RENDERER"]
        if renderer.lower().startswith(driver):
            return moderngl, ctx
        seen.append(renderer)
        ctx.release()
    raise Fail("unavailable", f"asked EGL for Mesa's {driver} but got {seen}; " + INSTALL_HINT)


def set_uniform(member, name, value):
    import numpy as np
    fmt = member.fmt or ""
    kind = fmt[-1:]
    dtype = {"f": np.float32, "d": np.float64, "i": np.int32, "I": np.uint32}.get(kind)
    if dtype is None:
        raise Fail("state", f"uniform {name!r} has a type this module cannot set ({fmt})")
    arr = np.asarray(value)
    shape = MATRIX_TYPES.get(member.gl_type)
    if shape is not None and arr.ndim >= 2:
        # Math layout (rows, cols) -> GL column-major: cols x rows in memory order.
        cols, rows = shape
        if arr.shape[-2:] != (rows, cols):
            raise Fail("shape", f"uniform {name!r} is a mat{cols}x{rows}: give arrays of shape "
                       f"({rows}, {cols}) (math layout), got {arr.shape}")
        arr = np.swapaxes(arr, -1, -2)
    flat = np.ascontiguousarray(arr, dtype=dtype).reshape(-1)
    expect = member.dimension * member.array_length
    if flat.size != expect:
        raise Fail("shape", f"uniform {name!r} takes {expect} values ({member.array_length} x "
                   f"{fmt}), got {flat.size} (shape {arr.shape})")
    member.write(flat.tobytes())


def make_texture(moderngl, ctx, gl, spec):
    levels = spec["levels"]
    h, w, c = levels[0].shape
    tex = ctx.texture((w, h), c, levels[0].tobytes(), dtype=spec["dtype"], alignment=1)
    if spec["generate_mipmaps"]:
        tex.build_mipmaps(spec["base_level"], spec["max_level"])
    elif len(levels) > 1:
        tex.build_mipmaps(0, len(levels) - 1)  # allocates the chain; overwritten below
        for i, level in enumerate(levels[1:], start=1):
            tex.write(level.tobytes(), level=i, alignment=1)
    tex.filter = (spec["min_filter"], spec["mag_filter"])
    if spec["max_anisotropy"] > 1.0:
        tex.anisotropy = spec["max_anisotropy"]
    gl.check("texture upload")
    ws, wt = spec["wrap_s"], spec["wrap_t"]
    moderngl_wraps = {GL_REPEAT: True, GL_CLAMP_TO_EDGE: False}
    raw_wraps = []
    if ws in moderngl_wraps:
        tex.repeat_x = moderngl_wraps[ws]
    else:
        raw_wraps.append((GL_TEXTURE_WRAP_S, ws))
    if wt in moderngl_wraps:
        tex.repeat_y = moderngl_wraps[wt]
    else:
        raw_wraps.append((GL_TEXTURE_WRAP_T, wt))
    gl.glActiveTexture(GL_TEXTURE0 + ctx.default_texture_unit)
    gl.glBindTexture(GL_TEXTURE_2D, tex.glo)
    for pname, value in raw_wraps:
        gl.glTexParameteri(GL_TEXTURE_2D, pname, value)
        gl.check(f"wrap mode {hex(value)}")
    border = (ctypes.c_float * 4)(*spec["border_color"])
    gl.glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border)
    gl.glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, spec["lod_bias"])
    gl.glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MIN_LOD, spec["min_lod"])
    gl.glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_LOD, spec["max_lod"])
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, spec["base_level"])
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, spec["max_level"])
    gl.check("texture parameters (border colour, LOD bias/range, base/max level)")
    gl.glBindTexture(GL_TEXTURE_2D, 0)
    return tex


_RAW_GL = []


def run(plan):
    moderngl, ctx = make_context(plan["driver"])
    try:
        return draw(moderngl, ctx, plan)
    finally:
        ctx.release()  # a fresh context per plan: no GL state carries over


def draw(moderngl, ctx, plan):
    info = dict(renderer=ctx.info["GL_RENDERER"], version=ctx.info["GL_VERSION"])
    if plan.get("probe"):
        return info
    import numpy as np
    if not _RAW_GL:
        _RAW_GL.append(RawGL())
    gl = _RAW_GL[0]
    gl.glGetError()  # start clean
    w, h = plan["width"], plan["height"]
    fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4, dtype="f1")],
                          depth_attachment=ctx.depth_renderbuffer((w, h)))
    fbo.color_mask = (True, True, True, True)
    fbo.depth_mask = True
    fbo.use()
    ctx.viewport = (0, 0, w, h)
    gl.glDisable(GL_DITHER)
    ctx.enable_only(moderngl.NOTHING)
    fbo.clear(*plan["clear_color"], depth=plan["clear_depth"])
    ctx.provoking_vertex = moderngl.LAST_VERTEX_CONVENTION

    programs = []
    for vs, fs in plan["programs"]:
        try:
            programs.append(ctx.program(vertex_shader=vs, fragment_shader=fs))
        except moderngl.Error as e:
            raise Fail("shader", f"GLSL did not compile or link:\n{e}\n--- fragment shader "
                       f"---\n{fs}")
    textures = [make_texture(moderngl, ctx, gl, spec) for spec in plan["textures"]]
    ctx.finish()
    t0 = time.perf_counter()

    for d in plan["draws"]:
        prog = programs[d["program"]]
        count = len(d["indices"]) if d["indices"] is not None else len(d["positions"])
        if count == 0:
            continue
        content = []
        for name, arr in [("parvo_position", d["positions"])] + d["attributes"]:
            if name in prog:  # the linker drops varyings the fragment shader does not use
                content.append((ctx.buffer(arr.tobytes()), f"{arr.shape[1]}f", name))
        ibo = None
        if d["indices"] is not None:
            ibo = ctx.buffer(d["indices"].tobytes())
        va = ctx.vertex_array(prog, content, index_buffer=ibo, index_element_size=4)
        for name, value in d["uniforms"].items():
            member = prog.get(name, None)
            if isinstance(member, moderngl.Uniform):
                set_uniform(member, name, value)
        for unit, (name, tex_index) in enumerate(d["samplers"]):
            member = prog.get(name, None)
            if isinstance(member, moderngl.Uniform):
                member.value = unit
            textures[tex_index].use(unit)
        st = d["state"]
        flags = moderngl.NOTHING
        if st["depth_func"] is not None:
            flags |= moderngl.DEPTH_TEST
        if st["cull_face"] is not None:
            flags |= moderngl.CULL_FACE
        if st["blend"] is not None:
            flags |= moderngl.BLEND
        ctx.enable_only(flags)
        if st["depth_func"] is not None:
            ctx.depth_func = st["depth_func"]
        if st["cull_face"] is not None:
            ctx.cull_face = st["cull_face"]
        ctx.front_face = st["front_face"]
        if st["blend"] is not None:
            ctx.blend_func = st["blend"]["func"]
            ctx.blend_equation = st["blend"]["equation"]
            gl.glBlendColor(*st["blend"]["color"])
        fbo.color_mask = st["color_mask"]
        fbo.depth_mask = st["depth_mask"]
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        va.render(moderngl.TRIANGLES, vertices=count)
        gl.check("the draw")
        va.release()
        for buf, _, _ in content:
            buf.release()
        if ibo is not None:
            ibo.release()

    ctx.finish()
    seconds = time.perf_counter() - t0
    color = np.frombuffer(fbo.read(components=4, dtype="f1"), np.uint8).reshape(h, w, 4)
    depth = np.frombuffer(fbo.read(components=1, attachment=-1, dtype="f4"),
                          np.float32).reshape(h, w)
    gl.check("the readback")
    return dict(color=np.ascontiguousarray(color[::-1]),
                depth=np.ascontiguousarray(depth[::-1]), seconds=seconds, **info)


def main(in_path, out_path):
    try:
        with open(in_path, "rb") as f:
            plan = pickle.load(f)
        payload = {"ok": run(plan)}
    except Fail as e:
        payload = {"error": (e.kind, e.message)}
    except Exception:
        payload = {"error": ("internal", traceback.format_exc())}
    with open(out_path, "wb") as f:
        pickle.dump(payload, f, protocol=pickle.HIGHEST_PROTOCOL)


def serve():
    # Protocol on the original stdout: one "done" line per plan; anything libraries print to
    # stdout goes to stderr instead, so it cannot corrupt the protocol.
    proto = os.fdopen(os.dup(1), "wb", buffering=0)
    os.dup2(2, 1)
    for line in sys.stdin.buffer:
        in_path, out_path = line.decode().rstrip("\n").split("\t")
        main(in_path, out_path)
        proto.write(b"done\n")


if sys.argv[1] == "--serve":
    serve()
else:
    main(sys.argv[1], sys.argv[2])
'''
