"""``draw``: one draw call through every stage of the pipeline.

    vertices -> vertex processor -> primitive assembly -> clipping -> rasterization
             -> interpolation -> fragment processor -> per-fragment operations -> framebuffer

Opaque draws (no blending) resolve visibility first and shade each visible pixel once; if the
shader discards, or the draw blends, fragments go through the per-fragment operations in
primitive order instead. Both give GL's result. The shading of an opaque draw by a built-in
program waits until the colours are needed (:meth:`Framebuffer.defer`), so that where later
draws cover it, it is not shaded at all.
"""

import contextlib
from dataclasses import dataclass
from functools import partial

import numpy as np

from . import lanes
from .assembly import assemble_triangles
from .clipping import clip_triangles
from .errors import ParvoError, ShaderError, ShapeError
from .fragment import BUILTINS, Fragments, colour_error, run_fragment_shader
from .framebuffer import Framebuffer
from .interpolation import frag_coords, interpolate
from .jit import compile_fragment_shader, fragment_inputs, uniform_inputs
from .per_fragment import apply_fragment_ops, clear_uncovered, write_visible
from .program import Inputs, Program
from .rasterization import (covered_fragments, quad_primitives, rasterize, resolve_visibility,
                            setup_triangles, visible_quads)
from .state import make_state
from .vertex import check_attributes, run_vertex_shader

__all__ = ["draw", "DrawStats", "set_num_threads", "get_num_threads"]

# Quads shaded per fragment-shader call: 64k fragments. Each call costs a fixed time (the
# shader's NumPy calls, the kernels' dispatch) that smaller chunks pay more often, more than
# they gain from keeping the temporaries in the cache (docs/performance.md).
CHUNK_QUADS = 16384
# For a compiled shader in an opaque draw, whose chunks are looped over in compiled code
# (_kernels.chunks): few enough for the chunk's inputs and the shader's arrays to stay in
# the cache.
COMPILED_CHUNK_QUADS = 512


@dataclass
class DrawStats:
    """What one draw did, stage by stage."""

    vertices: int = 0
    triangles: int = 0
    nonfinite: int = 0  # dropped: a vertex had a NaN or infinite clip coordinate
    outside: int = 0  # dropped: wholly outside one clip plane
    clipped: int = 0  # crossed a clip plane and were clipped
    rasterized: int = 0  # triangles after clipping, culling and degenerate ones
    quads: int = 0  # 2x2 quads shaded
    fragments: int = 0  # covered fragments shaded (helpers not counted)
    discarded: int = 0
    path: str = ""  # "visibility" or "ordered"

    # The framebuffer whose shading of the draw waits (Framebuffer.defer), if it does: reading
    # quads or fragments shades it first, so they count what was shaded, less what later draws
    # had covered by then.
    _waiting = None

    def __getattribute__(self, name):
        if name in _SHADED:
            waiting = object.__getattribute__(self, "_waiting")
            if waiting is not None:
                waiting.flush()
        return object.__getattribute__(self, name)


_SHADED = frozenset(("quads", "fragments"))


def draw(framebuffer, program, attributes, indices=None, uniforms=None, *, depth_test=None,
         depth_mask=True, cull_face=None, front_face="ccw", blend=None,
         color_mask=(True, True, True, True), viewport=None, depth_range=(0.0, 1.0)):
    """Draw triangles into ``framebuffer`` with ``program``, as glDrawElements would.

    Parameters
    ----------
    framebuffer : Framebuffer
    program : Program
    attributes : dict of name -> (N,) or (N, k) array
        Vertex attributes, one row per vertex; the vertex shader gets them by name.
    indices : (T, 3) or (3T,) integer array, optional
        Triangles; without them every 3 consecutive vertices form one.
    uniforms : dict, optional
        Passed to both shaders (attribute access: ``u.mvp``).
    depth_test : None or one of "never", "less", "equal", "lequal", "greater", "notequal",
        "gequal", "always"
        None disables the test (and depth writes), as GL's default.
    depth_mask : bool
        glDepthMask.
    cull_face : None, "back", "front" or "front_and_back"
    front_face : "ccw" or "cw"
    blend : None, "alpha", "premultiplied", "additive", "multiply", a parvo.Blend or a dict
    color_mask : 4 bools
    viewport : (x, y, width, height), default the whole framebuffer
    depth_range : (near, far), default (0, 1)

    Returns
    -------
    DrawStats
    """
    # Check everything before drawing anything.
    if not isinstance(framebuffer, Framebuffer):
        raise ParvoError(f"framebuffer must be a parvo.Framebuffer, got "
                         f"{type(framebuffer).__name__}")
    if not isinstance(program, Program):
        raise ParvoError(f"program must be a parvo.Program, got {type(program).__name__}")
    state = make_state(framebuffer.size, depth_test, depth_mask, cull_face, front_face, blend,
                       color_mask, viewport, depth_range)
    attrs, n = check_attributes(attributes)
    triangles = assemble_triangles(indices, n)
    if uniforms is not None and not isinstance(uniforms, dict):
        raise ShapeError(f"uniforms must be a dict of name -> value, got {type(uniforms).__name__}")
    u = Inputs(uniforms or {})
    if program.jit:
        u = uniform_inputs(u)  # what a compiled fragment shader gets
    lanes.wake(pool_threads())  # (while the vertex shader runs)
    with _blas_on_calling_thread():
        return _draw(framebuffer, program, attrs, n, triangles, u, state)


def _draw(framebuffer, program, attrs, n, triangles, u, state):
    stats = DrawStats(vertices=n, triangles=len(triangles))

    # Vertex processor.
    vout = run_vertex_shader(program, attrs, n, u)
    clash = {f[0] for f in vout.layout.fields} & set(BUILTINS)
    if clash:
        raise ShaderError(f"varying names {sorted(clash)} are reserved for built-in inputs")

    # A compiled fragment stage, when the program has one for these uniforms (opaque draws):
    # the same result as the shaders, in one pass over the visibility buffer. On a process's
    # first draw, what the draw calls after visibility is compiled in a second process, if it
    # is not in the compile cache, while this one compiles the stages before it. A compiled
    # shader and its chunk loop, which only this process can compile, are compiled first
    # instead, with what the draw calls after visibility, while the second process compiles
    # what the loop calls (first: the loop is compiled after the shader) and the stages
    # before visibility.
    stage = None
    if state.blend is None and program.compiled is not None:
        stage = program.compiled(u, vout.layout)
    # A draw with a compiled stage that can wait (frozen(), and base: the built-in programs')
    # and writes whole pixels waits to be shaded (its pixels that later draws cover are then
    # never shaded); any other draw first shades those that wait.
    defer = stage is not None and hasattr(stage, "frozen") and all(state.color_mask)
    if not defer:
        framebuffer.flush()
    if state.blend is None and _first_draw():
        from ._kernels import ahead

        after = _kernels_after_visibility(program, stage)
        if program.jit and stage is None:
            ahead.compile_ahead(_interpolation_kernels() + _kernels_before_visibility())
            _compile_chunk_loop(program, u, vout.layout, after)
            _settle()
        else:
            ahead.compile_ahead(after)

    # Primitive assembly and clipping.
    clipped = clip_triangles(vout.position, vout.varyings, vout.layout.modes, triangles,
                             state.viewport)
    stats.nonfinite, stats.outside, stats.clipped = (clipped.n_nonfinite, clipped.n_outside,
                                                     clipped.n_clipped)

    # Rasterization: setup, culling, binning.
    setup = setup_triangles(clipped.position, clipped.triangles, state, framebuffer.size)
    stats.rasterized = setup.n_drawn
    if stats.rasterized == 0:
        stats.path = "none"
        return stats
    ctx = (program, u, vout.layout, clipped, setup)

    if state.blend is None:
        # (A shader's draw puts the depth back if its shader discards.)
        saved_depth = framebuffer.depth_state() if stage is None else None
        if defer:
            batch = framebuffer.defer_batch(len(setup.start) - 1, len(setup.IW))
            vis = resolve_visibility(setup, framebuffer, state, batch)
            _settle()
            stats.path = "visibility"
            stats._waiting = framebuffer
            framebuffer.defer(partial(_shade_later, stats, stage.frozen(), framebuffer, vis,
                                      setup, clipped, state, batch[1]))
            return stats
        if stage is not None:
            vis = resolve_visibility(setup, framebuffer, state)
            _settle()
            stats.quads, stats.fragments = stage(framebuffer, vis, setup, clipped, state)
            stats.path = "visibility"
            return stats
        vis, counts = resolve_visibility(setup, framebuffer, state, quads=True)
        _settle()
        quads = visible_quads(vis, setup, counts)
        # A clear not yet written, when the draw writes every channel, is written after it,
        # where it covers nothing (and kept unwritten again if it fails): no colours to save.
        clear = None
        if all(state.color_mask):
            clear = framebuffer.take_color_clear()[1]
        framebuffer.write_clear()  # else before shaders write from several threads
        try:
            complete = _shade_visible(ctx, quads, framebuffer, state, save=clear is None)
        except BaseException:
            # The shader failed: leave the framebuffer as it was (its colours are back).
            if clear is not None:
                framebuffer.return_color_clear(clear)
            framebuffer.restore_depth(saved_depth)
            raise
        if complete:
            if clear is not None:
                clear_uncovered(framebuffer, vis, clear)
            stats.path = "visibility"
            _count(stats, quads, None)
            return stats
        # The shader discards: visibility depends on it, so draw in primitive order.
        if clear is not None:
            framebuffer.return_color_clear(clear)
        framebuffer.restore_depth(saved_depth)

    _settle()
    quads = rasterize(setup)
    F = 4 * len(quads)
    rgba = np.empty((F, 4), np.float32)
    kill = np.empty(F, np.bool_)
    z = np.empty(F, np.float32)

    def keep(q0, q1, out, discarded, coord):
        rgba[4 * q0 : 4 * q1] = out
        kill[4 * q0 : 4 * q1] = discarded
        z[4 * q0 : 4 * q1] = coord[:, 2]

    _shade(ctx, quads, covered_fragments(quads), keep)
    apply_fragment_ops(framebuffer, quads, 0, len(quads), rgba, kill, z, state)
    stats.path = "ordered"
    _count(stats, quads, kill)
    return stats


# [(kernel, signature)] that a caller expects this process to call in a later draw
# (_expecting): compiled by it while it waits for a first draw's helper, rather than later.
_EXPECTED = []


@contextlib.contextmanager
def _expecting(tasks):
    """Within the block, this process expects to call ``tasks`` (declared as for
    ``_kernels.ahead``) in a later draw: :func:`_settle` compiles them while it waits."""
    _EXPECTED[:] = tasks
    try:
        yield
    finally:
        _EXPECTED.clear()


def _settle():
    """Wait for the helper of a first draw (if any) before calling what it compiles. While
    it works, compile the kernels expected later that it does not compile (other functions
    than its own: the two never compile one function at once)."""
    from ._kernels import ahead

    busy = ahead.compiling()
    if busy:
        _compile_declared([(kernel, sig) for kernel, sig in _EXPECTED if kernel not in busy])
        _EXPECTED.clear()
    ahead.settle()


def _compile_declared(tasks):
    """Compile [(kernel, signature)] in this process (each loaded instead where the cache has
    it); a declaration out of date that does not compile is left for the call to compile its
    own."""
    from numba.core.errors import NumbaError

    for kernel, sig in tasks:
        try:
            kernel.compile(sig)
        except NumbaError:
            pass


# Declared signatures of kernels (see ``_kernels.ahead``): Numba's types, and a(dtype, ndim),
# the C-contiguous array.
def _types():
    from numba import types

    def a(dtype, ndim):
        return types.Array(dtype, ndim, "C")

    return (a, types.int64, types.int32, types.int8, types.uint8, types.float32,
            types.float64, types.boolean)


def _kernels_after_visibility(program, stage):
    """[(kernel, signature)] of what an opaque draw calls after resolving visibility whose
    argument types are known when it starts: a compiled stage's (``stage.kernels()``), else
    the shader path's (the visible quads, the clear where nothing was drawn; for a NumPy
    shader the covered fragments, :func:`_interpolation_kernels` and the colour writes), and
    the read-back's. A test checks them against a draw's."""
    from ._kernels import ops, raster

    if stage is not None:
        return list(getattr(stage, "kernels", list)())
    a, i64, i32, _, u8, f32, _, b = _types()
    lanes, color = (i64, i64), a(f32, 3)
    tasks = [(raster.visible_quads, lanes + (a(i32, 2), i64, a(i64, 1), a(i64, 1), a(i64, 1),
                                             a(i32, 1), a(i32, 1), a(u8, 1)))]
    if not program.jit:
        from numba import types

        # The shader's colours: Fortran-ordered from a shader of order "F".
        rgba = types.Array(f32, 2, "F") if program.order == "F" else a(f32, 2)
        tasks += ([(raster.covered_fragments, (a(u8, 1), a(b, 1)))] + _interpolation_kernels()
                  + [(ops.write_visible, (color, a(i32, 1), a(i32, 1), a(u8, 1), i64, i64,
                                          rgba, a(f32, 2), a(b, 1), b))])
    return tasks + [(ops.fill_uncovered, lanes + (color, a(i32, 2), a(f32, 1))),
                    (ops.to_unorm8, lanes + (color, a(u8, 3)))]


def _interpolation_kernels():
    """[(kernel, signature)] of the interpolation of a chunk's varyings and gl_FragCoord, and
    of its facing and primitive ids: what a NumPy shader's draw calls for each chunk, and a
    compiled shader's chunk loop from compiled code."""
    from ._kernels import interp, raster

    a, i64, i32, i8, _, f32, f64, b = _types()
    quads = (a(i64, 1), a(i32, 1), a(i32, 1))  # tri, qx, qy
    return [
        (interp.interpolate_quads, (i64, i64) + quads + (i64, i64, a(f64, 2), a(f64, 2),
                                                         a(i64, 2), a(f64, 2), a(i64, 1),
                                                         a(f32, 2), a(i8, 1), a(i64, 1),
                                                         a(i64, 1), a(f32, 1), a(f32, 2))),
        (raster.quad_primitives, (a(i64, 1), i64, i64, a(b, 1), a(i64, 1), a(i64, 1), a(b, 1),
                                  a(i64, 1)))]


def _kernels_before_visibility():
    """[(kernel, signature)] of what a draw calls from clipping to visibility (the
    classification and clipping of the triangles, their window coordinates, setup, binning and
    visibility), whose argument types do not depend on the draw. A test checks them against a
    draw's."""
    from ._kernels import clip, raster

    a, i64, i32, i8, u8, f32, f64, b = _types()
    lanes = (i64, i64)
    return [
        (clip._classify, lanes + (a(f32, 2), f64, f64, a(i64, 2), a(i32, 1), a(i32, 1),
                                  a(i8, 1))),
        (clip.count_classes, (a(i8, 1),)),
        (clip.clip_polygons, (a(f32, 2), a(f32, 2), a(b, 1), a(b, 1), a(i64, 2), a(i64, 1), f64,
                              f64, i64, a(f64, 2), a(f64, 2), a(i64, 2), a(i64, 1))),
        (raster._windows, lanes + (a(f32, 2),) + (f64,) * 6 + (a(f64, 1),) * 4
         + (a(i64, 1),) * 2),
        (raster.count_drawn, lanes + (a(i64, 1), a(i64, 1), a(i64, 2), b, i64, a(i64, 1),
                                      a(i64, 1))),
        (raster.setup_triangles, lanes + (a(f64, 1),) * 4 + (a(i64, 1),) * 2
         + (a(i64, 2), b) + (i64,) * 5 + (a(i64, 1), a(i64, 2), a(i64, 2), a(f64, 2),
                                          a(f64, 2), a(i64, 2), a(i64, 1), a(i64, 1),
                                          a(i64, 2), a(b, 1), a(i32, 2), a(f64, 2), a(i64, 1),
                                          a(i64, 1))),
        (raster.bin_lanes, lanes + (a(i32, 2), a(i64, 1), i64, a(i64, 2), a(i64, 1), b,
                                    a(i64, 1))),
        (raster.resolve_visibility, lanes + (a(i64, 2), a(i64, 2), a(f64, 2), a(i64, 1),
                                             a(i64, 2), a(f64, 2), a(i32, 2), a(i64, 1),
                                             a(i64, 1), i64, a(f32, 2), a(i32, 2), i64, b,
                                             f64, i64, a(u8, 1), a(i64, 1), a(i64, 1))),
    ]


def _chunk_loop_kernels(program, u, fragments):
    """[(kernel, signature)]: the chunk loop an opaque draw of the compiled shader
    ``program`` calls with uniforms ``u`` (:func:`parvo.jit.uniform_inputs`) and shader inputs
    of the types of ``fragments`` (:func:`_chunk_inputs`); the draw's arrays are declared. A
    test checks it against a draw's."""
    from numba import typeof

    from ._kernels import chunks

    a, i64, i32, i8, u8, f32, f64, b = _types()
    shader = chunks.Shader(program.fragment)
    kernel = chunks.shade_chunks if shader.cached else chunks.shade_chunks_uncached
    frags = typeof(fragments)
    sig = ((shader.type, frags, frags, a(f32, 1), a(f32, 1), a(i64, 1), a(i64, 1), a(i64, 1),
            typeof(u), a(i64, 1), i64)
           + (a(i64, 1), a(i32, 1), a(i32, 1), a(u8, 1))  # the quads
           + (a(f64, 2), a(f64, 2), a(i64, 2), a(f64, 2), a(i64, 1))  # Z, IW, vid, bary, prov
           + (a(f32, 2), a(i8, 1), a(b, 1), a(i64, 1), a(i64, 1))  # varyings ... source
           + (a(f32, 3), a(f32, 2), a(b, 1), a(b, 1), a(i64, 1)))  # colour, old ... status
    return [(kernel, sig)]


def _compile_chunk_loop(program, u, layout, then=()):
    """Compile the shader and the chunk loop of a compiled shader's opaque draw before its
    arrays exist (:func:`_chunk_loop_kernels`), then the kernels ``then`` [(kernel,
    signature)] (:func:`_compile_declared`). A shader that does not compile is left for the
    draw to report, where it always does."""
    from numba.core.errors import NumbaError

    fragments = _chunk_inputs(layout, 1)[0]
    try:
        compile_fragment_shader(program, fragments, u)
        for kernel, sig in _chunk_loop_kernels(program, u, fragments):
            kernel.compile(sig)
    except (ParvoError, NumbaError):
        pass
    _compile_declared(then)


def _first_draw():
    """Whether no draw of this process has reached rasterization yet (its kernels are still
    to be compiled, or loaded from the cache)."""
    from ._kernels.raster import setup_triangles

    return not getattr(setup_triangles, "signatures", True)


def _shade_visible(ctx, quads, framebuffer, state, save=True):
    """Shade the visible quads and write their covered pixels, chunk by chunk as each is
    shaded. Returns False, with the colours as they were, if the shader discarded a covered
    fragment (visibility then depends on the shader); a shader error puts them back too.
    Without ``save``, the colours replaced are not kept, nor put back: the caller does it.
    """
    if ctx[0].jit:
        return _shade_visible_compiled(ctx, quads, framebuffer, state, save)
    written = []  # (q0, q1, the colours each chunk replaced)
    discards = []
    covered = covered_fragments(quads)

    def write(q0, q1, out, discarded, coord):
        if discarded.any() and (discarded & covered[4 * q0 : 4 * q1]).any():
            discards.append(q0)
            return
        if not save:
            write_visible(framebuffer, quads, q0, q1, out, state)
            return
        old = np.empty(out.shape, np.float32)
        write_visible(framebuffer, quads, q0, q1, out, state, old)
        written.append((q0, q1, old))

    def undo():
        for q0, q1, old in written:
            write_visible(framebuffer, quads, q0, q1, old, state, clamp=False)

    try:
        _shade(ctx, quads, covered, write, stop=discards, coords=False)
    except BaseException:
        undo()
        raise
    if discards:
        undo()
    return not discards


def _shade_visible_compiled(ctx, quads, framebuffer, state, save):
    """:func:`_shade_visible` for a compiled shader: the same chunks' work, looped over in
    compiled code (:func:`parvo._kernels.chunks.shade_chunks`), COMPILED_CHUNK_QUADS quads a
    chunk, one call per thread; the same result."""
    from ._kernels import chunks as _chunks

    program, u, layout, clipped, setup = ctx
    nq, chunk = len(quads), COMPILED_CHUNK_QUADS
    nchunks = -(-nq // chunk)
    threads = _shader_threads(nchunks, program)
    source = clipped.source

    lanes = [_chunk_inputs(layout, min(chunk, nq), source.dtype) for _ in range(threads)]
    tail = _chunk_inputs(layout, nq % chunk or chunk, source.dtype)
    compile_fragment_shader(program, lanes[0][0], u)
    step = layout.planes(1)[1]
    old = np.empty((4 * nq if save else 0, 4), np.float32)
    written = np.zeros(nchunks, np.bool_)
    status = np.zeros(4, np.int64)
    claims = np.zeros(1, np.int64)
    s = setup

    shader = _chunks.Shader(program.fragment)
    kernel = _chunks.shade_chunks if shader.cached else _chunks.shade_chunks_uncached

    def run(lane):
        full, flat, base = lanes[lane]
        kernel(shader, full, tail[0], flat, tail[1], base, tail[2], step, u, claims, chunk,
               quads.tri, quads.qx, quads.qy, quads.mask, s.Z, s.IW, s.vid, s.bary, s.prov,
               clipped.varyings, layout.modes, s.front, s.src, source, framebuffer.color, old,
               state.color_mask, written, status)

    def undo():
        if save:
            for c in np.flatnonzero(written):
                q0, q1 = c * chunk, min((c + 1) * chunk, nq)
                write_visible(framebuffer, quads, q0, q1, old[4 * q0 : 4 * q1], state,
                              clamp=False)

    try:
        _each(run, range(threads), threads)
    except BaseException:
        undo()
        raise
    if status[0] == _chunks.BAD_SHAPE:
        undo()
        n = 4 * (min((status[3] + 1) * chunk, nq) - status[3] * chunk)
        raise colour_error(n, f"shape ({status[1]}, {status[2]})")
    if status[0] == _chunks.DISCARDED:
        undo()
        return False
    return True


def _chunk_inputs(layout, n, source=np.int64):
    """A chunk of n quads of a compiled shader: its inputs (primitive ids of dtype
    ``source``), the flat buffer of their varyings and where each column starts in it."""
    F = 4 * n
    flat = np.empty(F * layout.width, np.float32)
    frags = fragment_inputs(layout.split(flat, F), np.empty((F, 4), np.float32),
                            np.empty(F, np.bool_), np.empty(F, np.bool_), np.empty(F, source))
    return frags, flat, layout.planes(F)[0]


# The number of bits set in a quad's 4-bit coverage mask.
_COVERED = np.array([bin(m).count("1") for m in range(16)], np.int64)


def _shade_later(stats, stage, framebuffer, vis, setup, clipped, state, base, image=None):
    """The compiled stage of a draw whose shading waited: its pixels still seen in ``vis``
    (and the 8-bit ``image`` of the colours, if given: see ``Framebuffer.flush``)."""
    stats._waiting = None
    stats.quads, stats.fragments = stage(framebuffer, vis, setup, clipped, state, base, image)


def _count(stats, quads, kill):
    stats.quads = len(quads)
    stats.fragments = int(_COVERED[quads.mask].sum())
    if kill is not None and kill.any():
        stats.discarded = int((kill & covered_fragments(quads)).sum())


def set_num_threads(n):
    """Use ``n`` threads (1 to the number of cores Numba found): for the kernels, and for the
    fragment shader, which is called on up to ``n`` chunks of quads at once.

    Images do not depend on it: each pixel is computed the same way whichever thread does it.
    """
    import numba

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) \
            or not 1 <= n <= numba.config.NUMBA_NUM_THREADS:
        raise ParvoError(f"the number of threads must be an integer from 1 to "
                         f"{numba.config.NUMBA_NUM_THREADS}, got {n!r}")
    numba.set_num_threads(int(n))


def get_num_threads():
    """The number of threads parvo uses (see :func:`set_num_threads`)."""
    import numba

    return numba.get_num_threads()


_BLAS = []


def _blas_on_calling_thread():
    """A context in which BLAS (NumPy's matrix products) runs on the thread that calls it.

    parvo spreads a draw over the threads itself, shader chunks included; BLAS's own threads
    would only compete with them, and after a call they keep spinning for a while, taking
    the cores from parvo's kernels. A draw made from a pool thread changes nothing (the
    outermost draw has set it).
    """
    if _in_pool_thread():
        return contextlib.nullcontext()
    if not _BLAS:
        from threadpoolctl import ThreadpoolController

        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


def pool_threads():
    """How many of parvo's pool threads a piece of work may use: the thread count, or 1 from
    inside a pool thread (a draw made by a shader that parvo is running), which must not wait
    on the pool it is part of."""
    return 1 if _in_pool_thread() else get_num_threads()


def _in_pool_thread():
    """Whether this thread is one of parvo's pool threads (see :mod:`parvo.lanes`)."""
    import threading

    return threading.current_thread().name.startswith("parvo")


def chunk_pool(threads):
    """A pool of ``threads`` Python threads, made once, for the fragment shader's chunks
    (:func:`_each`)."""
    if threads not in _CHUNK_POOLS:
        from concurrent.futures import ThreadPoolExecutor

        _CHUNK_POOLS[threads] = ThreadPoolExecutor(threads, thread_name_prefix="parvo-chunks")
    return _CHUNK_POOLS[threads]


_CHUNK_POOLS = {}


def in_lanes(kernel, *args, threads=None):
    """kernel(lane0, step, *args) for lane0 = 0 .. step - 1 at once, lane 0 on this thread and
    each other on a thread of parvo's pool (:mod:`parvo.lanes`), or kernel(0, 1, *args) on
    this one: for a kernel that releases the GIL and deals its work to lanes. ``step``:
    ``threads``, else :func:`pool_threads`. A pool of Python threads rather than a parallel
    loop, whose body Numba compiles far more slowly. While the pool runs another kernel (of
    another thread, or of a lane's work), all the lanes run on this thread."""
    step = pool_threads() if threads is None else threads
    if step == 1 or not lanes.lane_pool(step).run(kernel, args):
        kernel(0, 1, *args)


def _shader_threads(chunks, program):
    """How many chunks to shade at once: the thread count, if the kernels allow it.

    Shaders run concurrently only under Numba's thread-safe layers (omp, tbb): the
    kernels a shader calls are then launched from several threads at once. A compiled shader
    runs on one thread at a time unless it releases the GIL (``numba.njit(nogil=True)``).
    """
    import numba

    n = min(pool_threads(), chunks)
    if program.jit and not program.fragment.targetoptions.get("nogil"):
        return 1
    if n <= 1:
        return 1
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel kernel has run yet
        return 1
    return n if layer in ("omp", "tbb") else 1


def _shade(ctx, quads, covered, emit, stop=None, coords=True):
    """Interpolate and run the fragment shader over all quads, CHUNK_QUADS at a time, and
    hand each chunk's results to ``emit(q0, q1, rgba, discarded, frag_coord)``: rgba
    (4 (q1 - q0), 4) float32, the discard mask and gl_FragCoord of quads [q0, q1) (None
    without ``coords``: a NumPy shader's gl_FragCoord is then computed only if it reads it).

    Chunks are shaded on several threads at once (see :func:`set_num_threads`), as GL runs
    fragment shader invocations in parallel and in no set order: a shader must not depend on
    the order of its calls, and ``emit`` is called from the thread that shaded the chunk.
    NumPy and parvo's kernels release the GIL while they work. Chunks not yet started when
    the list ``stop`` is no longer empty are skipped; a chunk that raises adds itself to it.
    ``covered``: :func:`covered_fragments` of the quads.
    """
    program, u, layout, clipped, setup = ctx
    helper_all = ~covered
    stop = [] if stop is None else stop
    planar = program.order == "F"

    def chunk(q0):
        if stop:
            return
        try:
            shade(q0)
        except BaseException:
            stop.append(q0)
            raise

    def shade(q0):
        q1 = min(q0 + CHUNK_QUADS, len(quads))
        eager = coords or program.jit  # a compiled shader's inputs are arrays
        values, coord = interpolate(setup, quads, q0, q1, clipped.varyings, layout,
                                    serial=threads > 1, coords=eager, planar=planar)
        front, ids = quad_primitives(setup, quads, q0, q1, clipped.source)
        if planar:
            frag_coord = partial(np.asfortranarray, coord) if eager else partial(
                _fortran_coords, setup, quads, q0, q1)
        else:
            frag_coord = coord if eager else partial(frag_coords, setup, quads, q0, q1)
        frags = (fragment_inputs if program.jit else Fragments)(
            values,
            frag_coord=frag_coord,
            front_facing=front,
            helper=helper_all[4 * q0 : 4 * q1],
            primitive_id=ids,
        )
        out, discarded = run_fragment_shader(program, frags, u)
        emit(q0, q1, out, discarded, coord if coords else None)

    starts = range(0, len(quads), CHUNK_QUADS)
    threads = _shader_threads(len(starts), program)  # read by shade()
    # (Between a NumPy shader's kernels Python runs: the pool's threads sleep meanwhile.)
    with contextlib.nullcontext() if program.jit else lanes.resting():
        _each(chunk, starts, threads)


def _fortran_coords(setup, quads, q0, q1):
    # gl_FragCoord of a program with order "F", computed when the shader first reads it.
    return np.asfortranarray(frag_coords(setup, quads, q0, q1))


def _each(work, items, threads):
    """work(item) for every item, on ``threads`` of the chunk pool (or this thread for 1).
    Every call has ended before the first error is raised, so that nothing writes after it.
    Meanwhile the kernels' pool rests (:func:`parvo.lanes.resting`): its threads would take
    the cores from the chunks' while they wait for a kernel."""
    if threads == 1:
        for item in items:
            work(item)
        return
    from concurrent.futures import wait

    with lanes.resting():
        futures = [chunk_pool(threads).submit(work, item) for item in items]
        wait(futures)
    for f in futures:
        f.result()
