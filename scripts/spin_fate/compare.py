#!/usr/bin/env python3
"""The envelope's prediction against the direct simulation, from two `softpinch track` folders:
the spin rms of the simulation's window that contains each time T, and the envelope's rms over
the same window (its rows weighted by the time each stands for).

    scripts/spin_fate/compare.py SIMULATION_DIR ENVELOPE_DIR [T ...]   (default T: 1e3 1e4 1e5)
"""
import csv
import math
import sys


def rows(folder):
    with open(f"{folder}/family_track.csv") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def envelope_rms(env, a, b):
    num = den = 0.0
    for r in env:
        lo, hi = max(r["t"], a), min(r["t"] + r["stride"] * r["period"], b)
        if hi > lo:
            num += (hi - lo) * r["spin_rms"] ** 2
            den += hi - lo
    return math.sqrt(num / den) if den > 0 else float("nan")


def main():
    sim, env = rows(sys.argv[1]), rows(sys.argv[2])
    times = [float(t) for t in sys.argv[3:]] or [1e3, 1e4, 1e5]
    print("T [s] | window [s] | simulated rms [rad/s] | envelope rms [rad/s] | difference")
    print("---|---|---|---|---")
    for T in times:
        w = next((r for r in sim if r["t"] <= T <= r["t_end"]), None) or min(sim, key=lambda r: abs(r["t_end"] - T))
        e = envelope_rms(env, w["t"], w["t_end"])
        print(f"{T:g} | {w['t']:.1f} to {w['t_end']:.1f} | {w['spin_rms']:.6g} | {e:.6g} | {100 * (e / w['spin_rms'] - 1):+.2f} %")


if __name__ == "__main__":
    main()
