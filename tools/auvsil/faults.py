"""Fault logs: LCM logs whose FAULTS events are replayed into a run.

``tools/sil.sh run SCENARIO --faults F.lcmlog`` starts ``auvsil_faults``, which
publishes each fault at the first lockstep tick at or after its time, so runs
with faults stay deterministic. Write a fault log with::

    python -m auvsil.faults --out F.lcmlog \\
        --fault t_s=60,target=fls,kind=dropout,duration_s=20 \\
        --fault t_s=90,target=vertical_altimeter,kind=stuck,value=5

or from YAML (``--spec faults.yaml`` holding ``faults: [{t_s: .., target: .., kind: ..}]``).
Targets and kinds are those of ``lcmtypes/fault_t.lcm``; a log recorded from a
run can serve as well (only its FAULTS channel is replayed).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import lcm
import yaml

TARGETS = ("vertical_altimeter", "forward_altimeter", "sss_port", "sss_starboard", "fls",
           "fin_top", "fin_bottom", "fin_port", "fin_starboard", "propeller", "nav")
KINDS = {"clear": 0, "dropout": 1, "stuck": 2, "bias": 3, "noise": 4, "scale": 5}


def make_fault(spec: dict):
    """A fault_t from {t_s, target, kind, value, duration_s}; ValueError on bad input."""
    from auvsil import fault_t

    unknown = set(spec) - {"t_s", "target", "kind", "value", "duration_s"}
    if unknown:
        raise ValueError(f"unknown fault keys {sorted(unknown)}")
    try:
        t_s = float(spec["t_s"])
        value = float(spec.get("value", 0.0))
        duration_s = float(spec.get("duration_s", 0.0))
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"fault {spec}: t_s, value and duration_s must be numbers") from e
    if not all(map(math.isfinite, (t_s, value, duration_s))) or t_s < 0 or duration_s < 0:
        raise ValueError(f"fault {spec}: times must be finite and >= 0, value finite")
    if spec.get("target") not in TARGETS:
        raise ValueError(f"fault {spec}: target must be one of {', '.join(TARGETS)}")
    if spec.get("kind") not in KINDS:
        raise ValueError(f"fault {spec}: kind must be one of {', '.join(KINDS)}")
    f = fault_t()
    f.utime = int(round(t_s * 1e6))
    f.target = spec["target"]
    f.kind = KINDS[spec["kind"]]
    f.value = value
    f.duration_s = duration_s
    return f


def write_fault_log(path: str | Path, specs: list[dict]) -> int:
    faults = sorted((make_fault(s) for s in specs), key=lambda f: f.utime)
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for f in faults:
        log.write_event(f.utime, "FAULTS", f.encode())
    log.close()
    return len(faults)


def _parse_cli_fault(text: str) -> dict:
    spec = {}
    for item in text.split(","):
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"'{item}': expected key=value")
        k, v = item.split("=", 1)
        spec[k.strip()] = v.strip()
    return spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m auvsil.faults", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="fault log to write")
    ap.add_argument("--fault", action="append", type=_parse_cli_fault, default=[],
                    help="t_s=..,target=..,kind=..[,value=..][,duration_s=..]")
    ap.add_argument("--spec", help="YAML file with a 'faults' list")
    args = ap.parse_args(argv)
    specs = list(args.fault)
    if args.spec:
        doc = yaml.safe_load(Path(args.spec).read_text()) or {}
        specs += list(doc.get("faults") or [])
    if not specs:
        ap.error("give at least one --fault or a --spec")
    try:
        n = write_fault_log(args.out, specs)
    except ValueError as e:
        ap.error(str(e))
    print(f"wrote {n} faults to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
