"""A minimal PNG reader for the tests (no PIL): 8-bit RGB, non-interlaced, as lumen writes them.

PNG (ISO/IEC 15948, W3C PNG 2nd ed.): an 8-byte signature, then chunks (length, type, data,
CRC); the IDAT data concatenated is a zlib stream of rows, each prefixed with its filter type
(0 None, 1 Sub, 2 Up, 3 Average, 4 Paeth; section 9).
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _paeth(a: int, b: int, c: int) -> int:
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def decode_png(data: bytes) -> np.ndarray:
    """The (H, W, 3) uint8 pixels of an 8-bit RGB PNG; AssertionError on anything else."""
    assert data[:8] == SIGNATURE, data[:8]
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc, = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert zlib.crc32(kind + body) == crc, f"bad CRC in {kind!r}"
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert (depth, colour, interlace) == (8, 2, 0), header  # 8-bit RGB, not interlaced
    raw = zlib.decompress(idat)
    stride = 3 * width
    assert len(raw) == height * (1 + stride), (len(raw), height, width)
    out = np.zeros((height, stride), np.uint8)
    previous = [0] * stride
    for y in range(height):
        kind, line = raw[y * (stride + 1)], list(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b, c = previous[i], previous[i - 3] if i >= 3 else 0
            line[i] = (line[i] + (0, a, b, (a + b) // 2, _paeth(a, b, c))[kind]) & 0xFF
        out[y] = previous = line
    return out.reshape(height, width, 3)
