"""Size limits checked before anything is allocated, so that a huge size is a clear error.

Every size a user can give (frame sizes, cube face sizes, the sizes an image file declares) is
checked here against what it would allocate; the error names the limit. The limits keep one
command's working memory within about :data:`MEMORY_BUDGET` bytes on the paths that work tile by
tile (``ps14 run``), and within a few times that on the cube map builders, which hold whole cubes.
"""

from __future__ import annotations

from ps14.diagnostics import InputError

#: Bytes one command may plan to allocate for one image or cube (2 GiB).
MEMORY_BUDGET = 2 << 30
#: The largest frame side of a scene (``--size WxH``): a 8192 x 8192 frame is rendered in bands
#: of rows, and its 8-bit RGBA result alone is 256 MiB.
MAX_FRAME_SIDE = 8192
#: The largest cube face edge (``--size N`` of cube maps, ``--input-size``): a 6 x 2048 x 2048
#: cube of float64 RGB, the builders' working precision, is 576 MiB, and they hold a few such
#: arrays (directions, weights, sums) at once.
MAX_FACE = 2048
#: Peak bytes per pixel of a whole-frame render (:func:`ps14.render.render`: the scene's geometry,
#: the input registers, the run and the composite at once; about 0.65 KiB measured, see
#: BENCHMARKS.md), which ``ps14 trace --html`` does; ``ps14 run`` works in bands instead.
WHOLE_FRAME_BYTES_PER_PIXEL = 1024
#: ... and of ``ps14 demo``, which holds four frames and the float64 ground truth (about 1.7 KiB
#: measured at 512x512).
DEMO_BYTES_PER_PIXEL = 2048
#: Digits accepted in a size before it is even converted (Python refuses to convert more than
#: 4300 digits; anything past 9 digits is over every limit here anyway).
MAX_DIGITS = 9


def gib(nbytes: float) -> str:
    """``nbytes`` as text in GiB (or MiB under 1 GiB)."""
    return f"{nbytes / (1 << 30):.3g} GiB" if nbytes >= 1 << 30 else f"{nbytes / (1 << 20):.3g} MiB"


def check_face(size: int, what: str = "size") -> int:
    """A cube face edge 1..:data:`MAX_FACE` (texels); InputError naming the limit otherwise."""
    if not 1 <= size <= MAX_FACE:
        raise InputError(f"{what} must be 1 to {MAX_FACE} texels per face edge (the largest cube map ps14 "
                         f"builds: 6 faces of {MAX_FACE}x{MAX_FACE}), got {size}")
    return int(size)


def check_frame(what: str, width: int, height: int, bytes_per_pixel: int) -> None:
    """A whole-frame computation of ``bytes_per_pixel`` bytes a pixel must fit
    :data:`MEMORY_BUDGET`; InputError ``"<what>: ..."`` naming the limit and the largest square
    frame that fits otherwise."""
    need = int(width) * int(height) * int(bytes_per_pixel)
    if need > MEMORY_BUDGET:
        side = int((MEMORY_BUDGET // bytes_per_pixel) ** 0.5)
        raise InputError(f"{what}: a {width}x{height} frame needs about {gib(need)} here, over the "
                         f"{gib(MEMORY_BUDGET)} memory limit (ps14.limits.MEMORY_BUDGET; about {side}x{side} "
                         f"pixels fit)")


#: The most pixels of a batch of inputs (``(N, k)`` arrays of ``ps14 run --inputs``): those of the
#: largest frame. A batch runs in bands of pixels, but its output is one row of N pixels, which is
#: assembled whole (at most 25 bytes a pixel: 8-bit and float RGBA, depth, kill mask) before it is
#: written.
MAX_BATCH = MAX_FRAME_SIDE * MAX_FRAME_SIDE


def check_inputs(what: str, shape: tuple[int, ...]) -> None:
    """The pixel shape of an inputs file (``(H, W)`` of an image, ``(N,)`` of a batch) must be
    within the frame limits: each side at most :data:`MAX_FRAME_SIDE` (an image runs in bands of
    whole rows), a batch at most :data:`MAX_BATCH` pixels; InputError ``"<what>: ..."`` naming the
    limit otherwise."""
    if len(shape) == 1:
        if int(shape[0]) > MAX_BATCH:
            raise InputError(f"{what}: a batch of {shape[0]} pixels is over the limit of {MAX_BATCH} "
                             f"(ps14.limits.MAX_BATCH, the pixels of a {MAX_FRAME_SIDE}x{MAX_FRAME_SIDE} frame)")
        return
    height, width = (int(n) for n in shape[:2])
    if max(width, height) > MAX_FRAME_SIDE:
        raise InputError(f"{what}: a {width}x{height} image of inputs is over the limit of {MAX_FRAME_SIDE} "
                         f"pixels a side (ps14.limits.MAX_FRAME_SIDE, as for --size)")


def check_image(what: str, width: int, height: int, channels: int, bytes_per_value: int) -> None:
    """An image of ``width x height x channels`` values of ``bytes_per_value`` bytes must fit
    :data:`MEMORY_BUDGET`; InputError ``"<what>: ..."`` naming the limit otherwise."""
    need = int(width) * int(height) * max(int(channels), 1) * int(bytes_per_value)
    if need > MEMORY_BUDGET:
        raise InputError(f"{what}: a {width}x{height} image with {channels} channels needs {gib(need)}, over "
                         f"the {gib(MEMORY_BUDGET)} limit of one image (ps14.limits.MEMORY_BUDGET)")


__all__ = ["DEMO_BYTES_PER_PIXEL", "MAX_BATCH", "MAX_DIGITS", "MAX_FACE", "MAX_FRAME_SIDE", "MEMORY_BUDGET",
           "WHOLE_FRAME_BYTES_PER_PIXEL", "check_face", "check_frame", "check_image", "check_inputs", "gib"]
