"""Read an LCM log (lcm-logger format) into numpy arrays per channel.

    log = read_log("runs/x/run.lcmlog")
    st = log["STATE_TRUTH"]            # a Channel
    st.north_m, st["depth_m"], st.t_s  # numpy arrays (one row per message)
    st.fin_rad                         # (n, 4) array for a fixed-size array field
    log["CAS_STATUS"].mode_name        # object array of str
    log["FLS_IMAGE"].message(-1)       # the generated LCM type, decoded

The file is parsed here (the event format is that of ``lcm.EventLog``: sync word
0xEDA1DA01, event number, receive time [us, wall clock], channel length, data
length, channel, data), so a truncated last event (a killed run) or a damaged
region is skipped instead of raising: ``log.truncated`` and ``log.corrupt_bytes``
say so. A damaged region is any run of bytes that is not an event (a bad sync word, a
channel name that is not 1..255 printable ASCII characters, a length past the end of
the file with events after it); reading resumes at the next sync word. LCM logs carry
no checksum, so a damaged value inside a message that still has its type's
fingerprint and length cannot be told from a real one. ``LogError`` is raised only for
a file that cannot be read or holds no event at all. ``LCM_SELF_TEST`` is skipped.

Decoding is lazy (a channel is decoded the first time it is asked for) and
vectorised: the type's layout is read from the generated Python class
(``__slots__``, ``__typenames__``, ``__dimensions__``), runs of fixed-size fields
are gathered for all messages at once into a big-endian numpy structured dtype,
strings and variable-length arrays are walked with per-message offset arrays.
Every message's 8-byte fingerprint is checked; messages of the wrong type or
inconsistent length are dropped and counted in ``Channel.n_bad``.

The channel to type table is docs/design.md's plus the lockstep protocol channels
(SIM_CLOCK, SIM_JOIN, SIM_ACK). A channel not in the table is decoded by the
fingerprint of its first message when that matches a known type.
"""

from __future__ import annotations

import importlib
import struct
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]

#: channel name -> LCM type name (package auvsil)
CHANNEL_TYPES: dict[str, str] = {
    "SIM_CLOCK": "sim_clock_t",
    "SIM_JOIN": "node_join_t",
    "SIM_ACK": "tick_ack_t",
    "STATE_TRUTH": "vehicle_state_t",
    "STATE_EST": "vehicle_state_t",
    "ACTUATOR_CMD": "actuator_cmd_t",
    "SONAR_RANGES": "sonar_ranges_t",
    "SONAR_TRUTH": "sonar_truth_t",
    "FLS_IMAGE": "sonar_image_t",
    "GUIDANCE": "guidance_t",
    "AUTOPILOT_REF": "autopilot_ref_t",
    "CAS_STATUS": "cas_status_t",
    "CLEARANCE_TRUTH": "clearance_t",
    "FAULTS": "fault_t",
    "IMU": "imu_t",
    "DVL": "dvl_t",
    "DEPTH": "depth_sensor_t",
    "ATTITUDE": "attitude_sensor_t",
    "NAV_STATUS": "nav_status_t",
    "SIM_SILENT": "sim_silent_t",
    "RUN_INFO": "run_info_t",
}

TYPE_NAMES = sorted(set(CHANNEL_TYPES.values()))
SKIP_CHANNELS = frozenset({"LCM_SELF_TEST"})

_SYNC = 0xEDA1DA01
_SYNC_BYTES = struct.pack(">I", _SYNC)
_HEADER = struct.Struct(">IqqII")  # sync, event number, utime, channel len, data len

# LCM primitive -> (numpy big-endian dtype, size in bytes)
_PRIM = {
    "int8_t": ("i1", 1),
    "boolean": ("i1", 1),
    "byte": ("u1", 1),
    "int16_t": (">i2", 2),
    "int32_t": (">i4", 4),
    "int64_t": (">i8", 8),
    "float": (">f4", 4),
    "double": (">f8", 8),
}


class LogError(RuntimeError):
    """The file cannot be read as an LCM log at all."""


def _printable(name: bytes) -> bool:
    return name.isascii() and all(32 < b < 127 for b in name)


def _ensure_types_path():
    """Make the generated LCM Python types (build/python/auvsil) importable as auvsil.X."""
    pkg = sys.modules.get("auvsil") or importlib.import_module("auvsil")
    gen = REPO / "build" / "python" / "auvsil"
    paths = list(getattr(pkg, "__path__", []))
    if gen.is_dir() and str(gen) not in paths:
        pkg.__path__.append(str(gen))


_type_cache: dict[str, type] = {}


def lcm_type(name: str) -> type:
    """The generated class for an LCM type name, e.g. ``lcm_type("clearance_t")``."""
    cls = _type_cache.get(name)
    if cls is None:
        try:
            mod = importlib.import_module(f"auvsil.{name}")
        except ImportError:
            _ensure_types_path()
            try:
                mod = importlib.import_module(f"auvsil.{name}")
            except ImportError as e:
                raise LogError(f"LCM Python type {name} not found: build the repo "
                               f"(lcm-gen writes build/python/auvsil)") from e
        cls = getattr(mod, name)
        _type_cache[name] = cls
    return cls


def _fingerprint(cls) -> int:
    return struct.unpack(">Q", cls._get_packed_fingerprint())[0]


def types_by_fingerprint() -> dict[int, type]:
    return {_fingerprint(lcm_type(n)): lcm_type(n) for n in TYPE_NAMES}


# ---------------------------------------------------------------------------
# Layout of a generated type, compiled once per class.


class _Layout:
    """Segments of a type: ("block", dtype, names) | ("string", name) | ("var", name, ...)."""

    def __init__(self, cls):
        self.cls = cls
        self.segments: list[tuple] = []
        self.supported = True
        block: list[tuple] = []
        for name, tn, dims in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__,
                                  strict=True):
            if tn in _PRIM and (dims is None or all(isinstance(d, int) for d in dims)):
                shape = () if dims is None else tuple(dims)
                block.append((name, _PRIM[tn][0], shape))
                continue
            if block:
                self.segments.append(("block", np.dtype(block)))
                block = []
            if tn == "string" and dims is None:
                self.segments.append(("string", name))
            elif tn in _PRIM and len(dims) == 1 and isinstance(dims[0], str):
                self.segments.append(("var", name, tn, dims[0]))
            else:
                self.supported = False  # nested types / multi-dim variable arrays
        if block:
            self.segments.append(("block", np.dtype(block)))
        self.fixed_size = None
        if self.supported and all(s[0] == "block" for s in self.segments):
            self.fixed_size = sum(s[1].itemsize for s in self.segments)


_layouts: dict[type, _Layout] = {}


def _layout(cls) -> _Layout:
    lay = _layouts.get(cls)
    if lay is None:
        lay = _layouts[cls] = _Layout(cls)
    return lay


def _native(arr: np.ndarray) -> np.ndarray:
    if arr.dtype.byteorder == ">":
        return arr.astype(arr.dtype.newbyteorder("="))
    return arr


def decode_columns(raw: bytes, offsets: np.ndarray, lengths: np.ndarray, cls):
    """Decode messages of ``cls`` stored at ``raw[offsets[i]:offsets[i]+lengths[i]]``.

    Returns (columns, ok): a dict field -> array over the good messages and the
    boolean mask of messages that decoded (right fingerprint, consistent length).
    """
    lay = _layout(cls)
    n = len(offsets)
    # bad messages are parked at offset 0 and read harmlessly: keep one block in range
    rawp = raw if len(raw) >= 65536 else bytes(raw) + bytes(65536)

    u8 = np.frombuffer(rawp, dtype=np.uint8)

    def gather(at, dt):
        size = dt.itemsize
        if size <= 16:  # a few bytes per message: fancy indexing
            return u8[at[:, None] + np.arange(size)].view(dt).reshape(len(at))
        # one contiguous slice per message: faster and far smaller than a fancy index
        return np.frombuffer(b"".join([rawp[o:o + size] for o in at.tolist()]), dtype=dt)

    offsets = np.asarray(offsets, dtype=np.int64)
    ends = offsets + np.asarray(lengths, dtype=np.int64)
    if lay.fixed_size is not None:  # one pass: fingerprint and every field
        dt = np.dtype([("__fp", ">u8")] + [(nm, sd.fields[nm][0]) for _, sd in lay.segments
                                            for nm in sd.names])
        ok = ends - offsets == dt.itemsize
        rec = gather(np.where(ok, offsets, 0), dt)
        ok &= rec["__fp"] == _fingerprint(cls)
        return {nm: _native(rec[nm][ok]) for nm in dt.names[1:]}, ok
    ok = ends - offsets >= 8
    if n:
        safe = np.where(ok, offsets, 0)
        fp = gather(safe, np.dtype(">u8"))
        ok &= fp == _fingerprint(cls)
    if not lay.supported:
        return _decode_slow(raw, offsets, ends, ok, cls)
    if all(sg[0] != "var" for sg in lay.segments):
        return _decode_grouped(lay, gather, offsets, ends, ok)
    off = offsets + 8
    cols: dict[str, np.ndarray] = {}

    def guard(need):
        # messages too short for the next `need` bytes are marked bad and parked at 0
        nonlocal off, ok
        ok &= off + need <= ends
        off = np.where(ok, off, 0)

    if lay.fixed_size is not None:
        ok &= ends - off == lay.fixed_size
    for seg in lay.segments:
        if seg[0] == "block":
            dt = seg[1]
            guard(dt.itemsize)
            rec = gather(off, dt)
            for name in dt.names:
                cols[name] = _native(rec[name])
            off = off + dt.itemsize
        elif seg[0] == "string":
            guard(4)
            slen = gather(off, np.dtype(">u4")).astype(np.int64)
            off = off + 4
            guard(slen)
            okl = ok.tolist()
            vals = [
                raw[o:o + k - 1].decode("utf-8", "replace") if good and k > 0 else ""
                for o, k, good in zip(off.tolist(), slen.tolist(), okl, strict=True)
            ]
            col = np.empty(n, dtype=object)
            col[:] = vals
            cols[seg[1]] = col
            off = off + np.where(ok, slen, 0)
        else:  # variable-length primitive array
            _, name, tn, dim = seg
            dt, size = _PRIM[tn]
            count = np.asarray(cols[dim], dtype=np.int64)
            ok &= count >= 0
            nbytes = np.where(ok, count, 0) * size
            guard(nbytes)
            col = np.empty(n, dtype=object)
            for i, (o, k, good) in enumerate(zip(off.tolist(), nbytes.tolist(), ok.tolist(),
                                                 strict=True)):
                if not good:
                    col[i] = b"" if tn == "byte" else np.zeros(0)
                elif tn == "byte":
                    col[i] = raw[o:o + k]
                else:
                    col[i] = np.frombuffer(raw, dtype=dt, count=k // size, offset=o).astype(
                        np.dtype(dt).newbyteorder("="))
            cols[name] = col
            off = off + nbytes
    ok &= off == ends
    return {k: v[ok] for k, v in cols.items()}, ok


def _decode_grouped(lay, gather, offsets, ends, ok):
    """Types with strings: find each message's string lengths, then decode each group of
    messages with the same lengths (a fixed layout) in one pass; strings are decoded
    once per distinct value."""
    n = len(offsets)
    off = offsets + 8
    slens = []
    for seg in lay.segments:
        if seg[0] == "block":
            ok &= off + seg[1].itemsize <= ends
            off = np.where(ok, off + seg[1].itemsize, 0)
        else:
            ok &= off + 4 <= ends
            sl = gather(np.where(ok, off, 0), np.dtype(">u4")).astype(np.int64)
            ok &= (sl >= 1) & (off + 4 + sl <= ends)
            sl = np.where(ok, sl, 1)
            slens.append(sl)
            off = np.where(ok, off + 4 + sl, 0)
    ok &= off == ends
    cols: dict[str, np.ndarray] = {}
    fields = []
    for seg in lay.segments:
        if seg[0] == "block":
            for nm in seg[1].names:
                fields.append(nm)
                cols[nm] = np.zeros(n, dtype=seg[1].fields[nm][0].newbyteorder("="))
                if seg[1].fields[nm][0].shape:
                    cols[nm] = np.zeros((n,) + seg[1].fields[nm][0].shape,
                                        dtype=seg[1].fields[nm][0].base.newbyteorder("="))
        else:
            fields.append(seg[1])
            cols[seg[1]] = np.empty(n, dtype=object)
    good = np.flatnonzero(ok)
    if len(good):
        keys = np.stack([sl[good] for sl in slens], axis=1)
        # one int64 per message for the grouping (a 1-D unique sorts fast)
        code = np.zeros(len(good), dtype=np.int64)
        for k in range(keys.shape[1]):
            code = code * (int(keys[:, k].max()) + 1) + keys[:, k]
        ucode, first, inv = np.unique(code, return_index=True, return_inverse=True)
        inv = inv.ravel()
        for g in range(len(ucode)):
            key = keys[first[g]]
            idx = good[inv == g]
            spec, k = [("__fp", ">u8")], 0
            for seg in lay.segments:
                if seg[0] == "block":
                    spec += [(nm, seg[1].fields[nm][0]) for nm in seg[1].names]
                else:
                    spec += [(f"__len{k}", ">u4"), (seg[1], f"S{int(key[k])}")]
                    k += 1
            rec = gather(offsets[idx], np.dtype(spec))
            for seg in lay.segments:
                if seg[0] == "block":
                    for nm in seg[1].names:
                        cols[nm][idx] = rec[nm]
                else:  # 'S' drops the terminating NUL; decode each distinct value once
                    vals = rec[seg[1]].tolist()
                    text = {b: b.decode("utf-8", "replace") for b in set(vals)}
                    col = np.empty(len(vals), dtype=object)
                    col[:] = [text[b] for b in vals]
                    cols[seg[1]][idx] = col
    for nm in fields:
        cols[nm] = cols[nm][ok]
    return cols, ok


def _decode_slow(raw, offsets, ends, ok, cls):
    msgs = []
    for i, (o, e) in enumerate(zip(offsets.tolist(), ends.tolist(), strict=True)):
        if not ok[i]:
            continue
        try:
            msgs.append(cls.decode(raw[o:e]))
        except Exception:  # noqa: BLE001 - a damaged message is dropped, not fatal
            ok[i] = False
    cols = {}
    for name in cls.__slots__:
        vals = [getattr(m, name) for m in msgs]
        try:
            cols[name] = np.asarray(vals)
        except ValueError:
            col = np.empty(len(vals), dtype=object)
            col[:] = vals
            cols[name] = col
    return cols, ok


# ---------------------------------------------------------------------------


class Channel:
    """All messages of one channel: columns of numpy arrays, one row per message."""

    def __init__(self, name, cls, columns, recv_utime, raw=None, spans=None, n_bad=0):
        self.name = name
        self.type = cls
        self.columns = columns
        self.recv_utime = recv_utime
        self.n_bad = n_bad
        self._raw = raw
        self._spans = spans  # (offsets, lengths) of the good messages

    def __len__(self):
        return len(self.recv_utime)

    def __getitem__(self, field):
        return self.columns[field]

    def __getattr__(self, field):
        cols = self.__dict__.get("columns")
        if cols is not None and field in cols:
            return cols[field]
        raise AttributeError(f"channel {self.__dict__.get('name')} has no field {field!r}")

    def __contains__(self, field):
        return field in self.columns

    @property
    def fields(self):
        return list(self.columns)

    @property
    def t_s(self) -> np.ndarray:
        """Message utime in seconds of simulated time."""
        return self.columns["utime"] * 1e-6 if "utime" in self.columns else np.zeros(len(self))

    def message(self, i: int):
        """Message ``i`` decoded into its generated LCM class."""
        offs, lens = self._spans
        o = int(offs[i])
        return self.type.decode(self._raw[o:o + int(lens[i])])

    def raw(self, i: int) -> bytes:
        offs, lens = self._spans
        o = int(offs[i])
        return self._raw[o:o + int(lens[i])]

    def __repr__(self):
        tn = self.type.__name__ if self.type else "?"
        return f"<Channel {self.name} {tn} n={len(self)} bad={self.n_bad}>"


def empty_channel(name: str, type_name: str | None = None) -> Channel:
    type_name = type_name or CHANNEL_TYPES.get(name)
    cls = lcm_type(type_name) if type_name else None
    cols = {}
    if cls is not None:
        cols, _ = decode_columns(b"", np.zeros(0, np.int64), np.zeros(0, np.int64), cls)
    return Channel(name, cls, cols, np.zeros(0, np.int64), b"", (np.zeros(0), np.zeros(0)))


class Log:
    """An indexed LCM log; channels decode on first access."""

    def __init__(self, path, raw, index, n_events, truncated, corrupt_bytes, skipped):
        self.path = Path(path)
        self.raw = raw
        self._index = index  # channel -> (offsets, lengths, recv_utime)
        self.n_events = n_events
        self.truncated = truncated
        self.corrupt_bytes = corrupt_bytes
        self.skipped = skipped  # channel -> events skipped (LCM_SELF_TEST)
        self._cache: dict[str, Channel] = {}
        self._by_fp = None
        recv = [ix[2] for ix in index.values() if len(ix[2])]
        self.first_recv_utime = int(min(r[0] for r in recv)) if recv else None
        self.last_recv_utime = int(max(r[-1] for r in recv)) if recv else None

    @property
    def channels(self) -> list[str]:
        return sorted(self._index)

    @property
    def wall_time_s(self) -> float:
        """Span of the receive timestamps (wall clock of the logger)."""
        if self.first_recv_utime is None:
            return 0.0
        return (self.last_recv_utime - self.first_recv_utime) * 1e-6

    def count(self, name: str) -> int:
        ix = self._index.get(name)
        return 0 if ix is None else len(ix[0])

    def __contains__(self, name):
        return name in self._index

    def type_of(self, name: str):
        tn = CHANNEL_TYPES.get(name)
        if tn is not None:
            return lcm_type(tn)
        ix = self._index.get(name)
        if ix is None or not len(ix[0]):
            return None
        if self._by_fp is None:
            self._by_fp = types_by_fingerprint()
        o = int(ix[0][0])
        if ix[1][0] < 8:
            return None
        return self._by_fp.get(struct.unpack_from(">Q", self.raw, o)[0])

    def __getitem__(self, name: str) -> Channel:
        ch = self._cache.get(name)
        if ch is not None:
            return ch
        if name not in self._index:
            raise KeyError(f"{self.path}: no channel {name!r} (has {', '.join(self.channels)})")
        offs, lens, recv = self._index[name]
        cls = self.type_of(name)
        if cls is None:
            ch = Channel(name, None, {}, recv, self.raw, (offs, lens))
        else:
            cols, ok = decode_columns(self.raw, offs, lens, cls)
            ch = Channel(name, cls, cols, recv[ok], self.raw, (offs[ok], lens[ok]),
                         n_bad=int((~ok).sum()))
        self._cache[name] = ch
        return ch

    def get(self, name: str) -> Channel:
        """The channel, or an empty one of the table's type when the log lacks it."""
        if name in self._index:
            return self[name]
        return empty_channel(name)

    @property
    def bad_messages(self) -> int:
        """Messages dropped so far (wrong type or inconsistent length) by the channels
        decoded up to now."""
        return sum(ch.n_bad for ch in self._cache.values())

    def decode_all(self) -> dict[str, Channel]:
        return {c: self[c] for c in self.channels}

    def __repr__(self):
        return f"<Log {self.path} events={self.n_events} channels={len(self._index)}>"


def read_log(path, channels=None) -> Log:
    """Index an LCM log file. ``channels``: keep only these (others are not indexed)."""
    path = Path(path)
    try:
        if path.is_dir():
            raise LogError(f"{path}: is a directory, not a log file")
        if path.exists() and not path.is_file():  # a FIFO or a device would block or never end
            raise LogError(f"{path}: is not a regular file")
        raw = path.read_bytes()
    except OSError as e:
        raise LogError(f"{path}: cannot read: {e.strerror}") from e
    keep = None if channels is None else set(channels)
    chans: dict[bytes, list[int]] = {}  # channel bytes -> flat [offset, length, utime, ...]
    drop: set[bytes] = set()
    n_events = 0
    corrupt = 0
    truncated = False
    size = len(raw)
    pos = 0
    unpack = _HEADER.unpack_from
    hsize = _HEADER.size
    while pos < size:
        if pos + hsize > size:  # a header cut short, or a few stray bytes at the end
            if raw[pos:pos + 4] == _SYNC_BYTES[:size - pos]:
                truncated = True
            else:
                corrupt += size - pos
            break
        sync, _evno, utime, clen, dlen = unpack(raw, pos)
        dstart = pos + hsize + clen
        end = dstart + dlen
        # a channel name is 1..255 printable ASCII characters; anything else is damage
        bad = sync != _SYNC or not 0 < clen <= 255
        if not bad:
            key = raw[pos + hsize:dstart]
            bad = key not in chans and not _printable(key)
        if not bad and end > size:
            # the last event cut short, or a damaged length with events after it
            bad = raw.find(_SYNC_BYTES, pos + 1) >= 0
            if not bad:
                truncated = True
                break
        if bad:
            nxt = raw.find(_SYNC_BYTES, pos + 1)
            if nxt < 0:
                corrupt += size - pos
                break
            corrupt += nxt - pos
            pos = nxt
            continue
        ent = chans.get(key)
        if ent is None:
            ent = chans[key] = []
            name = key.decode("utf-8", "replace")
            if name in SKIP_CHANNELS or (keep is not None and name not in keep):
                drop.add(key)
        ent += (dstart, dlen, utime)
        pos = end
        n_events += 1
    if n_events == 0 and size > 0 and not truncated:
        raise LogError(f"{path}: not an LCM log (no event found)")
    index, skipped = {}, {}
    for key, ent in chans.items():
        name = key.decode("utf-8", "replace")
        if key in drop:
            skipped[name] = skipped.get(name, 0) + len(ent) // 3
            continue
        arr = np.array(ent, dtype=np.int64).reshape(-1, 3)
        if name in index:  # two byte strings decoding to one name (invalid UTF-8)
            arr = np.concatenate([np.stack(index[name], axis=1), arr])
            arr = arr[np.argsort(arr[:, 0], kind="stable")]
        index[name] = (arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy())
    return Log(path, raw, index, n_events, truncated, corrupt, skipped)


def write_log(path, events) -> Path:
    """Write ``events`` (channel, message or bytes, receive utime [us]) with ``lcm.EventLog``.

    Used by tests and tools that craft logs; ``message`` may be a generated LCM
    object (encoded here) or already encoded bytes.
    """
    import lcm

    path = Path(path)
    log = lcm.EventLog(str(path), "w", overwrite=True)
    try:
        for channel, msg, recv_utime in events:
            data = msg if isinstance(msg, (bytes, bytearray)) else msg.encode()
            log.write_event(int(recv_utime), channel, bytes(data))
    finally:
        log.close()
    return path


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m auvsil.logs",
                                 description="Summarise the channels of an LCM log.")
    ap.add_argument("log")
    a = ap.parse_args(argv)
    try:
        log = read_log(a.log)
    except LogError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{log.path}: {log.n_events} events, wall {log.wall_time_s:.3f} s"
          + (", truncated last event" if log.truncated else "")
          + (f", {log.corrupt_bytes} corrupt bytes skipped" if log.corrupt_bytes else ""))
    for c in log.channels:
        ch = log[c]
        tn = ch.type.__name__ if ch.type else "unknown type"
        t = ch.t_s
        span = f"{t[0]:.3f} .. {t[-1]:.3f} s" if len(t) else "-"
        print(f"  {c:18s} {tn:16s} {len(ch):8d} msgs  {span}"
              + (f"  ({ch.n_bad} bad)" if ch.n_bad else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
