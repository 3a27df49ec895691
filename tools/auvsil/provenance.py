"""Messages in a run log that no participant of the run can have published.

LCM carries no sender, so anything on a run's multicast group can publish on its channels.
The lockstep leaves a foreign message only a few places to hide, and this module looks at
every one of them in the log (the logger records the bus in the order it hears it):

- ``no_tick``: a message stamped with a time at which the clock master published no tick
  (off the tick grid, before tick 0 or after the last tick);
- ``before_tick``: a message heard before the tick of its stamp was published (a
  participant publishes stamp t_k only after it has received tick k);
- ``duplicate``: a second message with the same stamp on a channel that its publisher
  writes once per tick (two publishers on the channel), or a second STOP of the clock;
- ``absent_publisher``: a message on a channel whose publisher is not in the run (given
  the run's participants, e.g. ``AUTOPILOT_REF`` in a run without the CAS).

``foreign_messages(log, participants)`` returns ``{reason: {channel: count}}`` (empty when
the log is clean); the metrics report its total as ``foreign_messages`` and tools/sil.sh
warns about it.
"""

from __future__ import annotations

import numpy as np

from .logs import Log

#: the participant that publishes each data channel (docs/design.md "Channels")
PUBLISHERS = {
    "STATE_TRUTH": "plant",
    "CLEARANCE_TRUTH": "plant",
    "RUN_INFO": "plant",
    "SONAR_RANGES": "sonar",
    "SONAR_TRUTH": "sonar",
    "FLS_IMAGE": "sonar",
    "STATE_EST": "gnc",
    "ACTUATOR_CMD": "gnc",
    "GUIDANCE": "gnc",
    "NAV_STATUS": "gnc",
    "IMU": "navsensors",
    "DVL": "navsensors",
    "DEPTH": "navsensors",
    "ATTITUDE": "navsensors",
    "AUTOPILOT_REF": "cas",
    "CAS_STATUS": "cas",
    "FAULTS": "faults",
}
#: channels several participants, or one several times a tick, may publish at one stamp
SHARED = frozenset({"FAULTS", "SIM_SILENT"})
#: participants that publish channels of others (a log replayed into a run)
RELAYS = frozenset({"replay"})


def _stamps(log: Log, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(offsets, utime) of a channel's messages whose first field is an int64 utime."""
    offs, lens, _ = log._index[name]
    ok = lens >= 16
    offs = offs[ok]
    u8 = np.frombuffer(log.raw, dtype=np.uint8)
    if not len(offs):
        return offs, np.zeros(0, np.int64)
    at = offs[:, None] + np.arange(8, 16)
    return offs, u8[at].copy().view(">i8").reshape(-1).astype(np.int64)


def foreign_messages(log: Log, participants=None) -> dict[str, dict[str, int]]:
    found: dict[str, dict[str, int]] = {}

    def add(reason: str, channel: str, n: int):
        if n:
            found.setdefault(reason, {})[channel] = found.get(reason, {}).get(channel, 0) + n

    if "SIM_CLOCK" not in log:
        return found  # not a lockstep run's log: nothing to hold the messages against
    clk = log["SIM_CLOCK"]
    offs, _ = clk._spans
    tick = clk.command == 0
    stops = int(np.sum(clk.command == 1))
    add("duplicate", "SIM_CLOCK", max(stops - 1, 0))
    add("duplicate", "SIM_CLOCK", len(clk.utime[tick]) - len(np.unique(clk.utime[tick])))
    add("no_tick", "SIM_CLOCK", int(np.sum(~tick & (clk.command != 1))))
    tick_u, first = np.unique(clk.utime[tick], return_index=True)
    tick_off = np.asarray(offs)[tick][first]
    relayed = participants is not None and bool(RELAYS & set(participants))
    for name in log.channels:
        if name == "SIM_CLOCK" or name not in PUBLISHERS and name not in SHARED:
            continue
        m_off, m_u = _stamps(log, name)
        if not len(m_u):
            continue
        if participants is not None and not relayed:
            owner = PUBLISHERS.get(name)
            if owner is not None and owner not in participants:
                add("absent_publisher", name, len(m_u))
                continue
        k = np.searchsorted(tick_u, m_u)
        kk = np.minimum(k, len(tick_u) - 1)
        on_tick = (
            (k < len(tick_u)) & (tick_u[kk] == m_u) if len(tick_u) else np.zeros(len(m_u), bool)
        )
        add("no_tick", name, int(np.sum(~on_tick)))
        add("before_tick", name, int(np.sum(on_tick & (m_off < tick_off[kk]))))
        if name not in SHARED:
            add("duplicate", name, len(m_u) - len(np.unique(m_u)))
    return found


def total(found: dict[str, dict[str, int]]) -> int:
    return sum(n for per in found.values() for n in per.values())


def describe(found: dict[str, dict[str, int]]) -> str:
    """One line: ``duplicate: STATE_TRUTH 3; no_tick: GUIDANCE 1``."""
    return "; ".join(
        f"{reason}: " + ", ".join(f"{ch} {n}" for ch, n in sorted(per.items()))
        for reason, per in sorted(found.items())
    )
