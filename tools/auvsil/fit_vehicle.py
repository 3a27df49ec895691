"""Refits the [FIT] values of config/vehicle/hugin1000.yaml to the thesis section 3.3 targets.

Nelder-Mead (numpy only) over eleven parameters, each evaluation four open-loop runs of
`auvsil_plant` with the candidate values as a `vehicle:` override. Prints the best values;
it does not edit the file.

    python -m auvsil.fit_vehicle [--binary PATH] [--iterations N]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

from auvsil import model_tests

NAMES = ["Y_uv=Z_uw", "N_ur", "M_uq", "Y_du2", "Z_du2", "K_up", "z_g", "X_uabsu", "N_uv=-M_uw",
         "propeller rate_limit_rps2", "crossflow factor"]
# The file's values (the result of the last fit).
X0 = [-608.0, -1320.0, -1839.0, 59.3, 106.0, -1455.0, 0.0146, -86.6, 1302.0, 0.0548, 0.0269]
# REMUS 100 quadratic drag scaled by lambda^(3+k) (Prestero 2001); the factor multiplies it.
CROSSFLOW = {"Y_vabsv": -1500.0, "Z_wabsw": -1500.0, "Y_rabsr": 82.8, "Z_qabsq": -82.8,
             "K_pabsp": -57.6, "M_wabsw": 123.0, "N_vabsv": -123.0, "M_qabsq": -83300.0,
             "N_rabsr": -41650.0}
WEIGHT_N = 1332.5 * 9.81
TARGETS = {  # key: (target, scale) -- thesis section 3.3
    "t1_u": (2.05, 0.02), "t1_t95": (50.0, 5.0), "t1_roll": (1.0, 0.2), "t2_r": (0.095, 0.003),
    "t2_v": (0.25, 0.03), "t2_u": (1.85, 0.03), "t3_q": (0.096, 0.003), "t3_w": (0.3, 0.04),
    "t4_roll": (43.0, 5.0)}


def overrides(x: np.ndarray) -> dict:
    yuv, nur, muq, ydu2, zdu2, kup, zg, xuu, nuv, rate, cf = (float(v) for v in x)
    n0, u0 = 2.65, 2.05
    return {
        "rigid_body": {"cg_m": [0.0, 0.0, zg]},
        "damping": {"Y_uv": yuv, "Z_uw": yuv, "N_ur": nur, "M_uq": muq, "K_up": kup,
                    "X_uabsu": xuu, "N_uv": nuv, "M_uw": -nuv},
        "crossflow": {k: v * cf for k, v in CROSSFLOW.items()},
        "fins": {"Y_du2": ydu2, "Z_du2": zdu2},
        "propeller": {"T_nn": -xuu * u0**2 / n0**2,
                      "Q_nn": zg * WEIGHT_N * math.sin(math.radians(1.0)) / n0**2,
                      "rate_limit_rps2": rate},
    }


def metrics(rows: list[model_tests.Row]) -> dict[str, float]:
    by = {(r.test, r.quantity): r.value for r in rows}
    return {"t1_u": by[(1, "surge settles [m/s]")], "t1_t95": by[(1, "95 % of surge reached [s]")],
            "t1_roll": by[(1, "steady roll [deg]")], "t2_r": by[(2, "yaw rate [rad/s]")],
            "t2_v": by[(2, "sway [m/s]")], "t2_u": by[(2, "surge [m/s]")],
            "t2_att": by[(2, "max |roll|, |pitch| [deg]")],
            "t3_q": by[(3, "peak pitch rate [rad/s]")], "t3_w": by[(3, "heave [m/s]")],
            "t4_roll": by[(4, "settled |roll| [deg]")], "t4_rollmax": by[(4, "max |roll| [deg]")],
            "t4_pitch": by[(4, "max pitch [deg]")]}


def cost(m: dict[str, float]) -> float:
    c = sum(((m[k] - v) / s) ** 2 for k, (v, s) in TARGETS.items())
    c += max(0.0, m["t4_pitch"] - 75.0) ** 2 / 4 + max(0.0, m["t4_rollmax"] - 52.0) ** 2
    c += max(0.0, m["t2_att"] - 2.0) ** 2 * 4
    return c


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", type=Path)
    ap.add_argument("--iterations", type=int, default=200)
    a = ap.parse_args(argv)
    binary = a.binary or model_tests.find_binary()
    if binary is None:
        print("fit_vehicle: auvsil_plant not found", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        def f(x: np.ndarray) -> float:
            if x[6] <= 0.001 or x[9] <= 0.01 or x[3] <= 0 or x[4] <= 0 or x[10] < 0:
                return 1e9
            try:
                data = model_tests.run_all(binary, overrides=overrides(x), workdir=Path(tmp))
            except RuntimeError:
                return 1e9
            return cost(metrics(model_tests.evaluate(data)))

        x0 = np.array(X0)
        simplex = [x0] + [x0 + np.eye(len(x0))[i] * 0.15 * abs(x0[i]) for i in range(len(x0))]
        vals = [f(s) for s in simplex]
        for it in range(a.iterations):
            order = np.argsort(vals)
            simplex = [simplex[i] for i in order]
            vals = [vals[i] for i in order]
            c = np.mean(simplex[:-1], axis=0)
            xr = c + (c - simplex[-1])
            fr = f(xr)
            if fr < vals[0]:
                xe = c + 2 * (c - simplex[-1])
                fe = f(xe)
                simplex[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
            elif fr < vals[-2]:
                simplex[-1], vals[-1] = xr, fr
            else:
                xc = c + 0.5 * (simplex[-1] - c)
                fc = f(xc)
                if fc < vals[-1]:
                    simplex[-1], vals[-1] = xc, fc
                else:
                    simplex = [simplex[0]] + [simplex[0] + 0.5 * (s - simplex[0])
                                              for s in simplex[1:]]
                    vals = [vals[0]] + [f(s) for s in simplex[1:]]
            if it % 20 == 0:
                print(f"iteration {it}: cost {min(vals):.4f}", flush=True)
        best = simplex[int(np.argmin(vals))]
    print("cost", min(vals))
    print(json.dumps(dict(zip(NAMES, [round(float(v), 5) for v in best], strict=True)), indent=1))
    print(json.dumps(overrides(best), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
