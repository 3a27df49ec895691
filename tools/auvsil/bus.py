"""LCM bus URLs the Python tools accept: the same rules as the C++ runtime
(common/runtime/src/bus.cpp), so traffic stays on the host.

``check_url(url)`` returns the URL's ttl (0 for ``memq://``) and raises
``BusUrlError`` for a provider other than ``udpm://`` and ``memq://``, a malformed
``udpm://A.B.C.D:PORT?ttl=0``, a udpm URL without an explicit ``ttl``, and a ttl
above 0 unless ``allow_ttl`` (then ``accept_url`` prints a warning). Every ``ttl=``
counts: liblcm takes the last one, so ``ttl=0&ttl=3`` is a ttl of 3.

CLI (for tools/sil.sh)::

    python -m auvsil.bus check URL [--allow-ttl]    # exit 0 ok, 2 refused
"""

from __future__ import annotations

import argparse
import re
import sys

#: liblcm's own default, made explicit: the tools never open an implicit bus
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"

_UDPM = re.compile(r"udpm://(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3}):(\d{1,5})(?:\?(.*))?")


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
    ap.add_argument("what", choices=["check"])
    ap.add_argument("url")
    ap.add_argument(
        "--allow-ttl", action="store_true", help="accept a ttl above 0 (with a warning)"
    )
    a = ap.parse_args(argv)
    try:
        accept_url("auvsil.bus", a.url, a.allow_ttl)
    except BusUrlError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
