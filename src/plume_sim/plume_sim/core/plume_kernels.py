"""Compiled kernels of the filament plume (numba): the step of (7.15)-(7.16) and the sum of (7.17).

:class:`plume_sim.core.plume.FilamentPlume` calls these on its preallocated buffers. They do
the arithmetic of the plain-numpy step kept in :mod:`plume_sim.core.plume_reference`, element by
element in the same order, so a seed gives the same plume to the last bit:

* :func:`draw` takes the random numbers of one step, in the reference's order (release ages,
  release directions, release radii, the random walk of (7.15)), from the plume's own
  ``numpy.random.Generator``. It runs numpy's PCG64 step and numpy's ziggurat normal
  (``random_standard_normal``, with numpy's tables as numba ships them) on the generator's
  state words in place (:func:`pcg64_words`), so the generator ends in the state numpy's
  own calls would leave and later numpy calls on it go on from there.
* :func:`release` places the new filaments (uniform in the source sphere, reflected at the
  floor and ceiling); :func:`advance` moves every filament by the flow and the random walk
  (7.15), reflects it, grows it (7.16), drops those that left the arena horizontally and
  overwrites the oldest beyond the storage (the ring buffer), compacting the buffers.
* :func:`kernel_sum` is (7.17) with the squared distance, summed over the filaments within
  ``cutoff`` widths of each point (direct differences; the reference expands
  ``|p - q|^2 = |p|^2 + |q|^2 - 2 p.q``, which loses up to ~1e-11 of the sum to cancellation).

Two numpy operations stay numpy because its SIMD loops round differently from the C library
numba calls: the cube root of the release radii (``u ** (1/3)``) is taken by the caller, and
the kernel sum's ``exp`` is the C library's (so concentrations agree with the reference to
floating-point tolerance, not to the bit).

Compiled functions are cached on disk (``cache=True``): ``NUMBA_CACHE_DIR`` (set by
``tools/with_env.sh`` to ``build/numba_cache``) or numba's default next to this file.
"""

from __future__ import annotations

import ctypes
import math
from typing import Optional

import numba
import numpy as np
from llvmlite import ir
from numba.extending import intrinsic
from numba.np.random._constants import (fi_double, ki_double, wi_double, ziggurat_nor_inv_r,
                                        ziggurat_nor_r)

#: PCG64's 128-bit multiplier (PCG_DEFAULT_MULTIPLIER_128), as two 64-bit words
_MULT_HI = np.uint64(2549297995355413924)
_MULT_LO = np.uint64(4865540595714422341)
_U1 = np.uint64(1)
_U8 = np.uint64(8)
_U11 = np.uint64(11)
_U58 = np.uint64(58)
_U63 = np.uint64(63)
_U64 = np.uint64(64)
_BYTE = np.uint64(0xff)
_MANTISSA = np.uint64(0x000fffffffffffff)
_TO_DOUBLE = 1.0 / 9007199254740992.0


def pcg64_words(rng: np.random.Generator) -> Optional[np.ndarray]:
    """Return a uint64[4] view of ``rng``'s PCG64 state (state lo, hi, increment lo, hi).

    The view aliases the generator's own memory: the kernels advance it in place. ``None``
    when ``rng`` is not a PCG64 generator or its memory does not hold the state numpy
    reports (another numpy layout); the caller then draws with numpy.
    """
    bit_generator = rng.bit_generator
    if type(bit_generator) is not np.random.PCG64:
        return None
    try:
        address = ctypes.c_void_p.from_address(bit_generator.ctypes.state_address).value
        words = np.ctypeslib.as_array((ctypes.c_uint64 * 4).from_address(address))
        state = bit_generator.state['state']
    except (AttributeError, KeyError, TypeError, ValueError):
        return None
    if (int(words[1]) << 64 | int(words[0])) != state['state'] or \
            (int(words[3]) << 64 | int(words[2])) != state['inc']:
        return None
    return words


@intrinsic
def _lcg128(typingctx, hi, lo, inc_hi, inc_lo):
    """Return (hi, lo) of ``state * MULT + inc`` mod 2^128 (PCG64's state step)."""
    sig = numba.types.UniTuple(numba.types.uint64, 2)(numba.types.uint64, numba.types.uint64,
                                                      numba.types.uint64, numba.types.uint64)

    def codegen(context, builder, signature, args):
        wide = ir.IntType(128)
        shift = ir.Constant(wide, 64)

        def join(h, lw):
            return builder.or_(builder.shl(builder.zext(h, wide), shift), builder.zext(lw, wide))
        state = join(args[0], args[1])
        inc = join(args[2], args[3])
        mult = ir.Constant(wide, (int(_MULT_HI) << 64) | int(_MULT_LO))
        new = builder.add(builder.mul(state, mult), inc)
        word = ir.IntType(64)
        out_hi = builder.trunc(builder.lshr(new, shift), word)
        out_lo = builder.trunc(new, word)
        return context.make_tuple(builder, signature.return_type, (out_hi, out_lo))
    return sig, codegen


@numba.njit(cache=True, inline='always')
def _next64(s):
    # numpy's pcg64_random_r: step the LCG, then the XSL-RR output of the new state
    hi, lo = _lcg128(s[1], s[0], s[3], s[2])
    s[0] = lo
    s[1] = hi
    x = hi ^ lo
    rot = hi >> _U58
    return (x >> rot) | (x << ((_U64 - rot) & _U63))


@numba.njit(cache=True, inline='always')
def _next_double(s):
    return np.float64(_next64(s) >> _U11) * _TO_DOUBLE


@numba.njit(cache=True)
def _normal_slow(s, idx, rabs, x):
    # the ziggurat's rare branches (about 1 draw in 100): the tail beyond the base strip
    # (idx 0) and the wedge test; returns (value, accepted)
    if idx == 0:
        while True:
            xx = -ziggurat_nor_inv_r * math.log1p(-_next_double(s))
            yy = -math.log1p(-_next_double(s))
            if yy + yy > xx * xx:
                if (rabs >> _U8) & _U1:
                    return -(ziggurat_nor_r + xx), True
                return ziggurat_nor_r + xx, True
    accepted = (fi_double[idx - 1] - fi_double[idx]) * _next_double(s) + fi_double[idx] < \
        math.exp(-0.5 * x * x)
    return x, accepted


@numba.njit(cache=True)
def draw(s, n, total, dt, ages, directions, uniforms, noise):
    """Draw one step's random numbers from the PCG64 state words ``s``, in the reference's order.

    Parameters
    ----------
    s : ndarray, uint64 (4,)
        generator state words (:func:`pcg64_words`), advanced in place.
    n, total : int
        filaments released this step, filaments stepped (old + new).
    dt : float
        s, step.
    ages, directions, uniforms : ndarray, shapes (>= n,), (>= n, 3), (>= n,)
        out: the new filaments' ages (``uniform * dt``, s), directions (standard normals) and
        the uniforms of their radii.
    noise : ndarray, shape (>= total, 3)
        out: standard normals of the random walk.
    """
    for i in range(n):                       # rng.random(n) * dt
        ages[i] = _next_double(s) * dt
    _fill_normal(s, directions.reshape(-1), 3 * n)         # rng.normal(size=(n, 3))
    for i in range(n):                       # rng.random((n, 1))
        uniforms[i] = _next_double(s)
    _fill_normal(s, noise.reshape(-1), 3 * total)          # rng.normal(size=(total, 3))


@numba.njit(cache=True)
def _fill_normal(s, flat, count):
    # the first ``count`` entries of ``flat`` (C order) with standard normals: numpy's
    # random_standard_normal (distributions.c), its common branch written out here
    for i in range(count):
        while True:
            r = _next64(s)
            idx = np.intp(r & _BYTE)
            r >>= _U8
            rabs = (r >> _U1) & _MANTISSA
            x = np.float64(rabs) * wi_double[idx]
            if r & _U1:
                x = -x
            if rabs < ki_double[idx]:
                break                        # 99 % of the draws
            x, accepted = _normal_slow(s, idx, rabs, x)
            if accepted:
                break
        flat[i] = x


@numba.njit(cache=True, inline='always')
def _reflect(z, lo, hi):
    # reflect off the floor, then the ceiling, then clip (a NaN stays NaN)
    if z < lo:
        z = 2 * lo - z
    if z > hi:
        z = 2 * hi - z
    if z < lo:
        z = lo
    elif z > hi:
        z = hi
    return z


@numba.njit(cache=True)
def release(pos, w2, birth, first, n, ages, directions, radius, source, initial_w2, t_end,
            z_lo, z_hi):
    """Place ``n`` new filaments at rows ``first ...``: uniform in the source sphere.

    ``radius`` holds ``source_radius * u ** (1/3)`` of each (numpy's power, as the reference);
    the point ``source + direction / |direction| * radius`` is reflected vertically; the width
    is the initial one and the birth ``t_end - age``.
    """
    for j in range(n):
        d0, d1, d2 = directions[j, 0], directions[j, 1], directions[j, 2]
        norm = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if norm == 0.0:
            norm = 1.0
        r = radius[j]
        i = first + j
        pos[i, 0] = source[0] + d0 / norm * r
        pos[i, 1] = source[1] + d1 / norm * r
        pos[i, 2] = _reflect(source[2] + d2 / norm * r, z_lo, z_hi)
        w2[i] = initial_w2
        birth[i] = t_end - ages[j]


@numba.njit(cache=True, inline='always')
def _walk(pos, w2, width, keep, noise, velocity, i, j, row, h, sd, grow, x_lo, x_hi, y_lo,
          y_hi, z_lo, z_hi):
    # one filament, row i: p += v h, then p += sd noise (7.15), z reflected; w^2 += gamma h
    # (7.16); kept while inside the arena horizontally
    x = (pos[i, 0] + velocity[row, 0] * h) + sd * noise[j, 0]
    y = (pos[i, 1] + velocity[row, 1] * h) + sd * noise[j, 1]
    z = (pos[i, 2] + velocity[row, 2] * h) + sd * noise[j, 2]
    pos[i, 0] = x
    pos[i, 1] = y
    pos[i, 2] = _reflect(z, z_lo, z_hi)
    w2[i] = w2[i] + grow
    width[i] = math.sqrt(w2[i])
    keep[j] = (x >= x_lo) & (x <= x_hi) & (y >= y_lo) & (y <= y_hi)


@numba.njit(cache=True)
def advance(pos, w2, width, birth, start, m, n, ages, noise, velocity, dt, walk_std,
            growth, bounds, capacity, keep):
    """Move, reflect, grow and recycle the ``m + n`` filaments from row ``start`` (7.15, 7.16).

    Old filaments move by ``dt``, new ones by their age: ``p += v h``, ``p += walk_std
    sqrt(h) noise``, z reflected at the floor and the ceiling, ``w^2 += growth h``. Those
    outside the arena horizontally are dropped, then the oldest beyond ``capacity``; the
    survivors keep their order (the rows on the cheaper side of the dropped ones move).

    Parameters
    ----------
    velocity : ndarray, shape (m + n, 3) or (1, 3)
        m/s, the flow at each filament, or one velocity for all.
    bounds : ndarray (6,)
        x_lo, x_hi, y_lo, y_hi, z_lo, z_hi of the arena, m.
    keep : ndarray of bool, shape (>= m + n,)
        scratch.

    Returns
    -------
    tuple of int
        (new window start, filaments kept, filaments overwritten).
    """
    total = m + n
    x_lo, x_hi, y_lo, y_hi, z_lo, z_hi = bounds[0], bounds[1], bounds[2], bounds[3], \
        bounds[4], bounds[5]
    stride = 0 if velocity.shape[0] == 1 else 1       # one velocity for all, or one each
    sd_old = walk_std * math.sqrt(dt)
    grow_old = growth * dt
    for j in range(m):
        _walk(pos, w2, width, keep, noise, velocity, start + j, j, j * stride, dt, sd_old,
              grow_old, x_lo, x_hi, y_lo, y_hi, z_lo, z_hi)
    for j in range(m, total):
        h = ages[j - m]
        _walk(pos, w2, width, keep, noise, velocity, start + j, j, j * stride, h,
              walk_std * math.sqrt(h), growth * h, x_lo, x_hi, y_lo, y_hi, z_lo, z_hi)
    kept = 0
    for j in range(total):
        kept += keep[j]
    overwritten = 0
    extra = kept - capacity
    if extra > 0:                            # the ring buffer: the oldest kept go first
        overwritten = extra
        for j in range(total):
            if extra == 0:
                break
            if keep[j]:
                keep[j] = False
                extra -= 1
        kept = capacity
    if kept < total:
        first = 0                            # first and last dropped filaments
        while keep[first]:
            first += 1
        last = total - 1
        while keep[last]:
            last -= 1
        gone = total - kept
        if last + 1 == gone:
            start += gone                    # only the oldest left: the window starts later
        elif last + 1 - gone <= total - first - gone:
            # move the survivors older than the last dropped one forward (order kept)
            out = start + last
            for j in range(last, -1, -1):
                if keep[j]:
                    i = start + j
                    if i != out:
                        _copy_row(pos, w2, width, birth, i, out)
                    out -= 1
            start = out + 1
        else:
            # move the survivors younger than the first dropped one back
            out = start + first
            for j in range(first, total):
                if keep[j]:
                    _copy_row(pos, w2, width, birth, start + j, out)
                    out += 1
    return start, kept, overwritten


@numba.njit(cache=True, inline='always')
def _copy_row(pos, w2, width, birth, src, dst):
    pos[dst, 0] = pos[src, 0]
    pos[dst, 1] = pos[src, 1]
    pos[dst, 2] = pos[src, 2]
    w2[dst] = w2[src]
    width[dst] = width[src]
    birth[dst] = birth[src]


@numba.njit(cache=True)
def kernel_sum(pos, width, start, m, points, cutoff, out):
    """Write ``sum_i w_i^-3 exp(-|p - p_i|^2 / w_i^2)`` (m^-3) at each point into ``out``.

    Over the filaments in rows ``[start, start + m)`` within ``cutoff`` widths of the point
    (7.17 with the squared distance). A filament farther than its cut-off radius from the
    points' bounding box in x or y is skipped before any per-point work.
    """
    npts = points.shape[0]
    for k in range(npts):
        out[k] = 0.0
    if npts == 0:
        return
    x_min = x_max = points[0, 0]
    y_min = y_max = points[0, 1]
    for k in range(1, npts):
        x_min = min(x_min, points[k, 0])
        x_max = max(x_max, points[k, 0])
        y_min = min(y_min, points[k, 1])
        y_max = max(y_max, points[k, 1])
    # (a non-finite point: no box, every filament is tried)
    boxed = math.isfinite(x_max - x_min) and math.isfinite(y_max - y_min)
    cx, hx = 0.5 * (x_min + x_max), 0.5 * (x_max - x_min)
    cy, hy = 0.5 * (y_min + y_max), 0.5 * (y_max - y_min)
    near = np.empty(m, dtype=np.bool_)
    for j in range(m):                       # (branch-free: vectorised)
        i = start + j
        box = cutoff * width[i] * 1.000001 + 1e-12      # (a hair wider than the cut-off)
        near[j] = (abs(pos[i, 0] - cx) <= hx + box) & (abs(pos[i, 1] - cy) <= hy + box)
    for j in range(m):
        if boxed and not near[j]:
            continue
        i = start + j
        w = width[i]
        reach = cutoff * w
        r2_cut = reach * reach
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        for k in range(npts):
            dx = points[k, 0] - px
            dy = points[k, 1] - py
            dz = points[k, 2] - pz
            r2 = dx * dx + dy * dy + dz * dz
            if r2 < r2_cut:
                inv_w2 = 1.0 / (w * w)
                out[k] += inv_w2 / w * math.exp(-r2 * inv_w2)


@numba.njit(cache=True)
def frozen_lag(lag, buf, head, period, out):
    """Write the frozen series ``lag`` s before its newest sample into ``out`` (N, channels).

    :meth:`plume_sim.core.flow.FrozenSeries.at_lag`, element by element: the lag clipped to
    the kept history, then linear interpolation between the two samples around it; a NaN lag
    gives NaN.
    """
    n = buf.shape[0]
    channels = buf.shape[1]
    top = (n - 2) * period
    for j in range(lag.shape[0]):
        value = lag[j]
        if value != value:
            for c in range(channels):
                out[j, c] = math.nan
            continue
        value = min(max(value, 0.0), top)
        k = value / period
        k0 = int(math.floor(k))
        frac = k - k0
        i0 = (head - k0) % n
        i1 = (head - k0 - 1) % n
        for c in range(channels):
            out[j, c] = (1 - frac) * buf[i0, c] + frac * buf[i1, c]


@numba.njit(cache=True)
def meander_velocity(cos_angle, sin_angle, speed, along, cross, vz, out):
    """Write ``(cos a along + sin a cross) speed`` with the vertical ``vz`` into ``out`` (N, 3)."""
    for j in range(out.shape[0]):
        c, s, u = cos_angle[j], sin_angle[j], speed[j]
        out[j, 0] = (c * along[0] + s * cross[0]) * u
        out[j, 1] = (c * along[1] + s * cross[1]) * u
        out[j, 2] = vz
