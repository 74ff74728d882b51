#!/usr/bin/env python3
"""Events of a gait-type Grand Challenge trial from its knee angle alone.

Reads a trial table (goniometer.csv or kinematics_right_leg.csv: a time column and a knee
angle column, deg), low-passes the angle with the zero-phase second-order Butterworth filter
genu applies to measured activities (6 Hz by default, forward and backward), and prints the
swing peaks (the largest flexions) and the heel strikes, each taken as the smallest flexion
between a swing peak and the loading-response flexion that follows it. These are the events
the run files under data/validation/ take their windows from: kinematics only, never forces.

  validation/trial_events.py ../shared/data/gc4-jw/trials/ngait_og5/goniometer.csv \
      --column goniometer_deg
"""
import argparse
import csv
import math


def lowpass(y, dt, cutoff_hz):
    """Second-order Butterworth, forward then backward (bilinear transform, prewarped)."""
    if cutoff_hz <= 0:
        return list(y)
    w = math.tan(math.pi * cutoff_hz * dt)
    k = w * w / (1 + math.sqrt(2) * w + w * w)
    b = [k, 2 * k, k]
    a1 = 2 * (w * w - 1) / (1 + math.sqrt(2) * w + w * w)
    a2 = (1 - math.sqrt(2) * w + w * w) / (1 + math.sqrt(2) * w + w * w)

    def one_pass(x):
        out, x1, x2, y1, y2 = [], x[0], x[0], x[0], x[0]
        for v in x:
            o = b[0] * v + b[1] * x1 + b[2] * x2 - a1 * y1 - a2 * y2
            out.append(o)
            x2, x1, y2, y1 = x1, v, y1, o
        return out

    return list(reversed(one_pass(list(reversed(one_pass(list(y)))))))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("table")
    p.add_argument("--time-column", default="time_s")
    p.add_argument("--column", default="knee_flexion_deg")
    p.add_argument("--cutoff-hz", type=float, default=6.0)
    p.add_argument("--swing-min-deg", type=float, default=40.0,
                   help="a flexion peak above this is a swing peak")
    args = p.parse_args()
    with open(args.table, newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r[args.time_column]) for r in rows]
    y = lowpass([float(r[args.column]) for r in rows], (t[-1] - t[0]) / (len(t) - 1),
                args.cutoff_hz)
    peaks = [i for i in range(1, len(y) - 1)
             if y[i] >= y[i - 1] and y[i] > y[i + 1] and y[i] > args.swing_min_deg]
    print(f"{args.table}: {t[0]:.3f}-{t[-1]:.3f} s, {args.column} low-passed at "
          f"{args.cutoff_hz:g} Hz")
    strikes = []
    # A table that starts in the loading response: the smallest flexion before its first
    # flexion peak is the heel strike, if it is not the first sample.
    first = next((i for i in range(1, len(y) - 1) if y[i] >= y[i - 1] and y[i] > y[i + 1]), 0)
    if first and (not peaks or first < peaks[0]) and y[first] <= args.swing_min_deg:
        low = min(range(first), key=lambda i: y[i])
        if low > 0:
            strikes.append(low)
            print(f"  heel strike {t[low]:.3f} s ({y[low]:.1f} deg), loading-response peak "
                  f"{t[first]:.3f} s ({y[first]:.1f} deg)")
    for pk in peaks:
        # The smallest flexion after the swing peak, before the angle rises again by 2 deg.
        j = pk
        low = pk
        while j + 1 < len(y) and y[j + 1] < y[low] + 2.0:
            j += 1
            if y[j] < y[low]:
                low = j
        print(f"  swing peak {t[pk]:.3f} s ({y[pk]:.1f} deg)")
        if j + 1 < len(y):
            strikes.append(low)
            rise = low
            while rise + 1 < len(y) and y[rise + 1] >= y[rise]:
                rise += 1
            print(f"  heel strike {t[low]:.3f} s ({y[low]:.1f} deg), loading-response peak "
                  f"{t[rise]:.3f} s ({y[rise]:.1f} deg)")
    for a, b in zip(strikes, strikes[1:]):
        print(f"  cycle {t[a]:.3f}-{t[b]:.3f} s: {t[b] - t[a]:.3f} s")


if __name__ == "__main__":
    main()
