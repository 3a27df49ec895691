"""LCM bus URLs the Python tools accept: the same rules as the C++ runtime
(common/runtime/src/bus.cpp), so traffic stays on the host.

``check_url(url)`` returns the URL's ttl (0 for ``memq://``) and raises
``BusUrlError`` for a provider other than ``udpm://`` and ``memq://``, a malformed
``udpm://A.B.C.D:PORT?ttl=0``, a udpm URL without an explicit ``ttl``, and a ttl
above 0 unless ``allow_ttl`` (then ``accept_url`` prints a warning). Every ``ttl=``
counts: liblcm takes the last one, so ``ttl=0&ttl=3`` is a ttl of 3.

``fresh_url()`` draws a URL for one run: a random group in 239.255.76.0/24 and an even
port P (P + 1 carries the lockstep control bus), both below the kernel's ephemeral port
range. Every LCM sender's socket is bound to an ephemeral port without SO_REUSEADDR, so a
bus port inside that range can collide with any process's sender and then cannot be bound
("Address already in use"): a run would fail at random before tick 0.

CLI (for tools/sil.sh)::

    python -m auvsil.bus check URL [--allow-ttl]    # exit 0 ok, 2 refused
    python -m auvsil.bus fresh                      # prints a fresh run URL
"""

from __future__ import annotations

import argparse
import random
import re
import sys
from pathlib import Path

#: liblcm's own default, made explicit: the tools never open an implicit bus
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"

_UDPM = re.compile(r"udpm://(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3}):(\d{1,5})(?:\?(.*))?")


#: the lowest bus port drawn; the highest stays below the ephemeral range
FRESH_PORT_MIN = 10000
_EPHEMERAL_RANGE = Path("/proc/sys/net/ipv4/ip_local_port_range")


def ephemeral_port_min(path: Path = _EPHEMERAL_RANGE) -> int:
    """The first port of the kernel's ephemeral range (Linux's default 32768 if unreadable)."""
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def fresh_url(rng: random.Random | None = None, ephemeral_min: int | None = None) -> str:
    """A random run URL whose port pair lies below the ephemeral range (see the module doc)."""
    rng = rng or random.Random()
    top = (ephemeral_min if ephemeral_min is not None else ephemeral_port_min()) - 2
    if top - FRESH_PORT_MIN < 2000:
        # A host whose ephemeral range starts low: no safe band, draw from the whole range
        # of registered ports (a collision then shows as a clear bind error).
        top = 60000
    port = 2 * rng.randint(FRESH_PORT_MIN // 2, top // 2)
    return f"udpm://239.255.76.{rng.randint(1, 254)}:{port}?ttl=0"


class BusUrlError(ValueError):
    """A bus URL the tools refuse; the message names the URL and the rule."""


def check_url(url: str, allow_ttl: bool = False) -> int:
    """The ttl of an accepted bus URL; BusUrlError for a refused one."""
    if not isinstance(url, str):
        raise BusUrlError(f"bus URL {url!r}: not a string")
    if url.startswith("memq://"):
        return 0
    if not url.startswith("udpm://"):
        raise BusUrlError(f"bus URL '{url}': only udpm:// (ttl=0) and memq:// are allowed")
    m = _UDPM.fullmatch(url)
    if not m:
        raise BusUrlError(f"bus URL '{url}': expected udpm://A.B.C.D:PORT?ttl=0")
    octets = [int(m.group(i)) for i in range(1, 5)]
    if not 224 <= octets[0] <= 239:
        raise BusUrlError(f"bus URL '{url}': {octets[0]}.x.x.x is not a multicast group")
    if any(o > 255 for o in octets[1:]):
        raise BusUrlError(f"bus URL '{url}': bad group address")
    if not 1 <= int(m.group(5)) <= 65535:
        raise BusUrlError(f"bus URL '{url}': bad port")
    values = [kv[4:] for kv in (m.group(6) or "").split("&") if kv.startswith("ttl=")]
    if not values:
        raise BusUrlError(f"bus URL '{url}': give ttl=0 explicitly (traffic stays on the host)")
    ttl = 0
    for v in values:
        if not (v.isascii() and v.isdigit() and len(v) <= 3 and int(v) <= 255):
            raise BusUrlError(f"bus URL '{url}': ttl must be a whole number in [0, 255]")
        ttl = max(ttl, int(v))
    if ttl and not allow_ttl:
        raise BusUrlError(
            f"bus URL '{url}': ttl > 0 is refused (traffic must stay on the "
            "host; --allow-ttl overrides)"
        )
    return ttl


def accept_url(program: str, url: str, allow_ttl: bool = False, stream=None) -> int:
    """check_url for a tool's --url; a ttl above 0 let through by allow_ttl is warned about."""
    ttl = check_url(url, allow_ttl)
    if ttl:
        print(
            f"{program}: warning: bus URL '{url}' has ttl={ttl} (--allow-ttl): LCM traffic "
            "leaves this host, and anyone on the network can read the run and publish into "
            "it (LCM has no authentication)",
            file=stream or sys.stderr,
        )
    return ttl


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m auvsil.bus", description="Check an LCM bus URL against auvsil's rules."
    )
    ap.add_argument("what", choices=["check", "fresh"])
    ap.add_argument("url", nargs="?")
    ap.add_argument(
        "--allow-ttl", action="store_true", help="accept a ttl above 0 (with a warning)"
    )
    a = ap.parse_args(argv)
    if a.what == "fresh":
        print(fresh_url())
        return 0
    if a.url is None:
        ap.error("check needs a URL")
    try:
        accept_url("auvsil.bus", a.url, a.allow_ttl)
    except BusUrlError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
