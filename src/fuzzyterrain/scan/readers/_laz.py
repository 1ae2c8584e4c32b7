"""Structure checks of a LAZ file before lazrs decodes it.

lazrs trusts the chunk table and the layer sizes of LAZ 1.4 chunks; damaged values make it
allocate tens of gigabytes, and a failed allocation in Rust aborts the whole process (no exception
to catch). So we check what it would allocate from, using the LASzip layout:

- the 8 bytes at the point-data offset point to the chunk table: ``version`` (u32, 0) and
  ``number_of_chunks`` (u32), which must match the point count and the chunk size of the
  ``laszip encoded`` VLR (record 22204);
- a layered (LAZ 1.4, compressor 3) chunk is the raw first point, the chunk's point count (u32),
  one u32 byte count per layer, then the layers; walking the chunks must stay inside the file and
  end at the chunk table. Layers: 9 for POINT14, 1 for RGB14, 2 for RGBNIR14, 1 for WAVEPACKET14
  and one per extra byte for BYTE14.
"""

from __future__ import annotations

import math
import mmap
import struct

from fuzzyterrain.errors import ScanFormatError

__all__ = ["check_laz_structure"]

_LASZIP_USER = b"laszip encoded"
_LASZIP_RECORD = 22204
_VLR_HEADER = 54
_VARIABLE_CHUNKS = 0xFFFFFFFF
_LAYERED = 3
_LAYERS = {10: 9, 11: 1, 12: 2, 13: 1}  # POINT14, RGB14, RGBNIR14, WAVEPACKET14
_BYTE14 = 14


def _laszip_vlr(
    data: bytes | mmap.mmap, header_size: int, offset: int, n_vlrs: int, src: str
) -> bytes:
    pos = header_size
    for _ in range(n_vlrs):
        if pos + _VLR_HEADER > offset:
            break
        user = data[pos + 2 : pos + 18].rstrip(b"\0")
        record, length = struct.unpack_from("<HH", data, pos + 18)
        if user == _LASZIP_USER and record == _LASZIP_RECORD:
            return data[pos + _VLR_HEADER : pos + _VLR_HEADER + length]
        pos += _VLR_HEADER + length
    msg = f"{src}: compressed points but no 'laszip encoded' VLR (damaged LAZ header)."
    raise ScanFormatError(msg)


def _walk_layered(
    data: bytes | mmap.mmap, start: int, end: int, n: int, record: int, layers: int, src: str
) -> None:
    pos, seen = start, 0
    while seen < n:
        head = pos + record
        if head + 4 + 4 * layers > end:
            break
        count = struct.unpack_from("<I", data, head)[0]
        sizes = struct.unpack_from(f"<{layers}I", data, head + 4)
        pos = head + 4 + 4 * layers + sum(sizes)
        if count < 1 or pos > end:
            break
        seen += count
    if seen != n or pos != end:
        msg = (
            f"{src}: LAZ chunks do not add up to the header's {n} points and the chunk table at "
            f"byte {end} (damaged chunk or layer sizes)."
        )
        raise ScanFormatError(msg)


def check_laz_structure(data: bytes | mmap.mmap, n: int, record: int, src: str) -> None:
    """Raise ScanFormatError if the LAZ chunk table or chunk layout of ``data`` is damaged.

    Parameters
    ----------
    data : bytes or mmap
        The whole file (its public header already checked).
    n : int
        Point count of the header.
    record : int
        Point record length of the header, bytes.
    src : str
        Named in messages.
    """
    header_size, offset, n_vlrs = struct.unpack_from("<HII", data, 94)
    vlr = _laszip_vlr(data, header_size, offset, n_vlrs, src)
    if len(vlr) < 34:
        msg = f"{src}: 'laszip encoded' VLR of {len(vlr)} bytes, expected at least 34."
        raise ScanFormatError(msg)
    compressor = struct.unpack_from("<H", vlr, 0)[0]
    chunk_size = struct.unpack_from("<I", vlr, 12)[0]
    n_items = struct.unpack_from("<H", vlr, 32)[0]
    if len(vlr) < 34 + 6 * n_items:
        msg = f"{src}: 'laszip encoded' VLR lists {n_items} items but holds fewer."
        raise ScanFormatError(msg)
    items = [struct.unpack_from("<HHH", vlr, 34 + 6 * i) for i in range(n_items)]
    if offset + 8 > len(data):
        msg = f"{src}: LAZ point data ends before its chunk-table offset."
        raise ScanFormatError(msg)
    table = struct.unpack_from("<q", data, offset)[0]
    if table == -1:  # written without a chunk table: lazrs then streams sequentially
        return
    if not offset + 8 <= table <= len(data) - 8:
        msg = f"{src}: LAZ chunk table at byte {table} is outside the file ({len(data)} bytes)."
        raise ScanFormatError(msg)
    version, n_chunks = struct.unpack_from("<II", data, table)
    if chunk_size == _VARIABLE_CHUNKS or chunk_size == 0:
        plausible = 1 <= n_chunks <= n
    else:
        plausible = n_chunks == math.ceil(n / chunk_size)
    if version != 0 or not plausible:
        msg = (
            f"{src}: LAZ chunk table (version {version}, {n_chunks} chunks) does not match "
            f"{n} points in chunks of {chunk_size} (damaged)."
        )
        raise ScanFormatError(msg)
    if compressor != _LAYERED:
        return
    layers = 0
    for kind, size, _ in items:
        if kind == _BYTE14:
            layers += size
        elif kind in _LAYERS:
            layers += _LAYERS[kind]
        else:
            return  # an item we do not know the layers of: leave the check to lazrs
    _walk_layered(data, offset + 8, table, n, record, layers, src)
