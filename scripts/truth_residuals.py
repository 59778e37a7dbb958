#!/usr/bin/env python3
"""Pseudorange residuals at the truth, from a skygraph_solve run.

Usage:
  skygraph_solve ... --truth=FILE --modes=MODE --sat_csv=true --out=DIR
  scripts/truth_residuals.py DIR MODE [--oracle_m=5 --write=MARKS.csv] [--cn0_rule [--cn0_drop_db=6] [--cn0_drop_sigmas=K]
                             [--cn0_pseudorange_m=4 [--strong_late_m=6,8,10]]] [--cn0_fading]

For every used satellite of every epoch with truth, the residual at the
solution (MODE_sats.csv `residual_m`) is moved to the truth position along the
line of sight: r_truth = r - u . e, with u the unit vector to the satellite in
ENU (from its azimuth and elevation) and e the solution's ENU error
(MODE.csv `error_e_m,error_n_m,error_v_m`). A metre of position changes a
20,000 km range by u . e to within 1e-7 m per metre squared, so this is the
residual that the satellite would have at the truth with the mode's clock.
The receiver clock at the truth is then taken per epoch and system as the
median of the lower half of those residuals (NLOS delays are positive, so
the smallest residuals are the line-of-sight ones), and subtracted.

Prints the mode's mean and standard deviation of the east, north and up
error, then, by elevation band and by C/N0 band, the count, the median and the
90th percentile of the residual at the truth and the fraction beyond 5 m and
15 m, and the mean of the residuals within 5 m (the "clean" ones: a trend
with elevation there is a vertical offset between the measurements and the
truth, not NLOS). With --write, writes a --nlos_file of every satellite-epoch
whose residual at the truth exceeds --oracle_m in magnitude: an oracle that
no detector can beat, for bounding what NLOS exclusion can give
(docs/factor_graph.md, "What bounds the HK drive"). With --cn0_rule, scores
the weak-signal rule of the LiDAR's possible buses (docs/perception.md, step
9) against those residuals: how many direct and reflected signals it calls weak.
With --cn0_pseudorange_m=M as well, the rule's second test too, as if a
possible bus hid every weak signal: each epoch's weak signals are tested
against the least-squares fix of the epoch's other used satellites (a clock
per system, weights 1/sigma^2 of MODE_sats.csv, the worst |v|/sigma above 3
left out while one more satellite than unknowns remains; core/consistency.h),
moved linearly from MODE's solution (use a snapshot mode, wls_esf: its
residuals are the fix's own), and stay weak only when at least M metres late.
With --strong_late_m=M1,M2,... as well, the rule for the signals that are
not weak (LosOptions::possible.strong_min_excess_m): each epoch's strong
signals, one at a time, against the fix of the others without the weak ones
(as if one box hid the weak signals and this one), and how many direct and
reflected strong signals are at least M late.
With --cn0_fading, prints how the direct signals' C/N0 spreads about its
elevation trend, per satellite and within a pass, and how long a fade lasts
(docs/simulator.md, step 4: the simulator's fading was set from this).
"""
import argparse
import collections
import csv
import math
import os
import statistics
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("mode")
    ap.add_argument("--oracle_m", type=float, default=5.0)
    ap.add_argument("--write", default="")
    ap.add_argument("--cn0_rule", action="store_true",
                    help="also score the possible-bus C/N0 rule (docs/perception.md step 9) against the residuals")
    ap.add_argument("--cn0_fading", action="store_true",
                    help="also print the spread and memory of the direct signals' C/N0 (docs/simulator.md, fading)")
    ap.add_argument("--cn0_drop_db", type=float, default=6.0)
    ap.add_argument("--cn0_drop_sigmas", type=float, default=0.0,
                    help="the drop is also at least this many sigmas of the band's spread (0: --cn0_drop_db only)")
    ap.add_argument("--strong_late_m", default="",
                    help="with --cn0_pseudorange_m: thresholds (comma-separated, metres) of the strong signals' rule")
    ap.add_argument("--cn0_pseudorange_m", type=float, default=None,
                    help="with --cn0_rule: a weak signal stays weak only when this many metres late against the fix "
                         "of the others (docs/perception.md step 9, the pseudorange's word)")
    ap.add_argument("--static_fit", action="store_true",
                    help="also fit one position over the whole log (a static receiver) to the residuals at the truth, "
                         "a clock per epoch and system, weights 1/sigma^2: without and with one constant zenith "
                         "delay (wet mapping 1/sin(el)); prints the ENU offset of each fit from the truth")
    a = ap.parse_args()
    sol_path = os.path.join(a.dir, a.mode + ".csv")
    sats_path = os.path.join(a.dir, a.mode + "_sats.csv")
    for p in (sol_path, sats_path):
        if not os.path.exists(p):
            sys.exit(f"truth_residuals: {p}: no such file (run skygraph_solve with --truth and --sat_csv=true)")
    err = {}
    week = {}
    with open(sol_path) as f:
        for r in csv.DictReader(f):
            if r.get("error_e_m", "") == "" or r.get("usable") != "1":
                continue
            err[r["gps_tow_s"]] = (float(r["error_e_m"]), float(r["error_n_m"]), float(r["error_v_m"]))
            week[r["gps_tow_s"]] = r["gps_week"]
    if not err:
        sys.exit(f"truth_residuals: {sol_path}: no epoch with a truth error")
    for k, name in enumerate(("east", "north", "up")):
        x = [e[k] for e in err.values()]
        print(f"{a.mode} {name} error: mean {statistics.mean(x):.2f} m, std {statistics.pstdev(x):.2f} m "
              f"over {len(x)} epochs")
    by_epoch = collections.defaultdict(list)
    seen = collections.defaultdict(list)  # every satellite with a C/N0, per epoch: (sat, elevation, cn0)
    at_fix = collections.defaultdict(list)  # used satellites per epoch: (sat, ENU unit vector, residual, sigma)
    with open(sats_path) as f:
        for r in csv.DictReader(f):
            t = r["gps_tow_s"]
            if r["cn0_dbhz"] not in ("", "nan"):
                seen[float(t)].append((r["sat"], float(r["elevation_deg"]), float(r["cn0_dbhz"])))
            if r["used"] != "1" or t not in err:
                continue
            e, n, v = err[t]
            az = math.radians(float(r["azimuth_deg"]))
            el = math.radians(float(r["elevation_deg"]))
            u = (math.sin(az) * math.cos(el), math.cos(az) * math.cos(el), math.sin(el))
            res = float(r["residual_m"]) - (u[0] * e + u[1] * n + u[2] * v)
            by_epoch[t].append((r["sat"], float(r["elevation_deg"]), float(r["cn0_dbhz"]), res))
            at_fix[float(t)].append((r["sat"], u, float(r["residual_m"]), float(r["sigma_m"])))
    rows = []  # (tow, sat, elevation, cn0, residual at the truth less the clock)
    for t, sats in by_epoch.items():
        for system in sorted(set(s[0][0] for s in sats)):
            group = [s for s in sats if s[0][0] == system]
            if len(group) < 2:
                continue
            low = sorted(s[3] for s in group)[: (len(group) + 1) // 2]
            clock = statistics.median(low)
            rows += [(t, s[0], s[1], s[2], s[3] - clock) for s in group]
    print(f"{len(rows)} satellite-epochs at {len(by_epoch)} epochs with truth ({a.mode})")

    def table(title, index, bands):
        print(f"{title:>12} {'n':>6} {'median':>7} {'p90':>7} {'>5m':>5} {'>15m':>5} {'clean mean':>10}")
        for lo, hi in bands:
            r = sorted(x[4] for x in rows if lo <= x[index] < hi)
            if not r:
                continue
            clean = [x for x in r if abs(x) < 5.0]
            print(f"{f'{lo:g}-{hi:g}':>12} {len(r):6d} {r[len(r) // 2]:7.2f} {r[9 * len(r) // 10]:7.2f} "
                  f"{sum(x > 5 for x in r) / len(r):5.2f} {sum(x > 15 for x in r) / len(r):5.2f} "
                  f"{(sum(clean) / len(clean) if clean else float('nan')):10.2f}")

    table("elevation", 2, [(0, 20), (20, 30), (30, 40), (40, 50), (50, 60), (60, 70), (70, 91)])
    if a.cn0_rule:
        cn0_rule(seen, rows, a.cn0_drop_db, a.cn0_drop_sigmas, at_fix if a.cn0_pseudorange_m is not None else None,
                 a.cn0_pseudorange_m, strong_late=[float(x) for x in a.strong_late_m.split(",") if x])
    if a.cn0_fading:
        cn0_fading(rows)
    table("C/N0", 3, [(0, 25), (25, 30), (30, 35), (35, 40), (40, 45), (45, 99)])
    if a.static_fit:
        static_fit(at_fix, err)
    if a.write:
        marked = 0
        with open(a.write, "w") as f:
            f.write("gps_week,gps_tow_s,sat\n")
            for t, sat, _, _, res in rows:
                if abs(res) > a.oracle_m:
                    f.write(f"{week[t]},{t},{sat}\n")
                    marked += 1
        print(f"{marked} satellite-epochs beyond {a.oracle_m:g} m written to {a.write}")


def static_fit(at_fix, err):
    """One position for the whole log against the residuals moved to the truth,
    a clock per epoch and system eliminated (weighted mean per group), without
    and with a constant zenith delay: whether the troposphere's error of a
    static log (docs/factor_graph.md, the simulated bus stop) is observable
    from its pseudoranges alone."""
    groups = collections.defaultdict(list)  # (tow, system) -> [(partials, residual at the truth, weight)]
    for t, sats in at_fix.items():
        e = err.get(f"{t:.3f}")
        if e is None:
            continue
        for sat, u, res, sigma in sats:
            if not sigma > 0:
                continue
            el = math.asin(max(min(u[2], 1.0), 1e-3))
            r_truth = res - (u[0] * e[0] + u[1] * e[1] + u[2] * e[2])
            groups[(t, sat[0])].append(([-u[0], -u[1], -u[2], 1.0 / math.sin(el)], r_truth, 1.0 / sigma ** 2))
    for n, name in ((3, "position only"), (4, "position + zenith delay")):
        normal = [[0.0] * n for _ in range(n)]
        rhs = [0.0] * n
        for g in groups.values():
            if len(g) < 2:
                continue
            w_sum = sum(w for _, _, w in g)
            mean_a = [sum(p[i] * w for p, _, w in g) / w_sum for i in range(n)]
            mean_b = sum(b * w for _, b, w in g) / w_sum
            for p, b, w in g:
                d = [p[i] - mean_a[i] for i in range(n)]
                for i in range(n):
                    rhs[i] += w * d[i] * (b - mean_b)
                    for j in range(n):
                        normal[i][j] += w * d[i] * d[j]
        x = solve(normal, rhs)
        if x is None:
            print(f"static fit, {name}: singular")
            continue
        extra = f", zenith delay {x[3]:+.3f} m" if n == 4 else ""
        print(f"static fit, {name}: east {x[0]:+.3f} m, north {x[1]:+.3f} m, up {x[2]:+.3f} m from the truth{extra}")


def solve(a, b):
    """x of a x = b (a square, symmetric positive definite), or None when singular."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        if abs(m[p][c]) < 1e-12:
            return None
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]
                m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] for i in range(n)]


def others_fix_residuals(used, candidates, fault_sigmas=3.0):
    """The candidates' residuals against the weighted least-squares fix of the
    other used satellites, moved linearly from the fix that gave the
    residuals (position + a clock per system), with the fault exclusion of
    core/consistency.h. used: (sat, u, residual, sigma); returns {sat: residual}
    (a candidate of a system the fix has none of, or no fix: absent)."""
    others = [s for s in used if s[0] not in candidates]
    while True:
        systems = sorted(set(s[0][0] for s in others))
        n = 3 + len(systems)
        if len(others) < n:
            return {}

        def row(s):
            return [-s[1][0], -s[1][1], -s[1][2]] + [1.0 if s[0][0] == g else 0.0 for g in systems]
        a = [[0.0] * n for _ in range(n)]
        b = [0.0] * n
        for s in others:
            h, w = row(s), 1.0 / max(s[3], 1e-3) ** 2
            for i in range(n):
                b[i] += w * h[i] * s[2]
                for j in range(n):
                    a[i][j] += w * h[i] * h[j]
        dx = solve(a, b)
        if dx is None:
            return {}
        v = [s[2] - sum(x * y for x, y in zip(row(s), dx)) for s in others]
        z = [abs(r) / max(s[3], 1e-3) for r, s in zip(v, others)]
        k = max(range(len(z)), key=lambda i: z[i])
        if z[k] > fault_sigmas and len(others) - 1 - n >= 1:
            others.pop(k)
            continue
        out = {}
        for s in used:
            if s[0] in candidates and s[0][0] in systems:
                out[s[0]] = s[2] - sum(x * y for x, y in zip(row(s), dx))
        return out


def cn0_rule(sats, rows, drop_db, drop_sigmas, at_fix=None, late_m=None, quantile=0.9, band_deg=5.0,
             spread_deg=15.0, min_samples=30, strong_late=()):
    """The rule of perception::Cn0Profile and LosClassifier::ClassifyPossible,
    applied to every used satellite-epoch: weak when its C/N0 is at least
    max(drop_db, drop_sigmas x spread) below the quantile of every C/N0 seen
    so far (this epoch included) in its elevation band, widened by
    neighbouring bands up to spread_deg until it holds min_samples; spread is
    (q0.9 - q0.75) / 0.607 of the same band. Scored against the residual at
    the truth: a signal within 3 m is direct, one more than 15 m long is
    reflected (NLOS or strong multipath). sats: per epoch (tow), every
    satellite's (sat, elevation, C/N0)."""
    bands = int(math.ceil(90.0 / band_deg)) + 1
    residual = {(float(t), sat): res for t, sat, _, _, res in rows}
    weak = {}
    drops = []
    # Causal: the epochs in time order, each epoch's values added before it is decided.
    hist = [collections.Counter() for _ in range(bands)]
    count = [0] * bands
    for t in sorted(sats):
        for _, el, cn0 in sats[t]:
            b = min(int(max(el, 0.0) // band_deg), bands - 1)
            hist[b][int(cn0 * 4)] += 1
            count[b] += 1
        for sat, el, cn0 in sats[t]:
            if (t, sat) not in residual:
                continue
            b = min(int(max(el, 0.0) // band_deg), bands - 1)
            lo = hi = b
            n = count[b]
            w = 1
            while n < min_samples and w <= int(spread_deg / band_deg + 1e-9):
                if b - w >= 0:
                    lo = b - w
                    n += count[lo]
                if b + w < bands:
                    hi = b + w
                    n += count[hi]
                w += 1
            if n < min_samples:
                continue
            merged = collections.Counter()
            for k in range(lo, hi + 1):
                merged.update(hist[k])
            cumulative = []  # (bin, values up to it), the bins in order
            for k in sorted(merged):
                cumulative.append((k, merged[k] + (cumulative[-1][1] if cumulative else 0)))

            def q(fraction):
                k = next((k for k, c in cumulative if c >= fraction * n), cumulative[-1][0])
                return (k + 0.5) * 0.25
            spread = (q(0.9) - q(0.75)) / (1.2816 - 0.6745)
            drop = max(drop_db, drop_sigmas * spread)
            drops.append(drop)
            weak[(t, sat)] = cn0 <= q(quantile) - drop
    drops.sort()
    print(f"C/N0 rule (weak: C/N0 <= the {quantile:g} quantile of its band - max({drop_db:g} dB, "
          f"{drop_sigmas:g} x its spread)), {len(weak)} satellite-epochs decided; drop median "
          f"{drops[len(drops) // 2] if drops else float('nan'):.1f} dB")
    print(f"{'residual at the truth':>24} {'n':>6} {'weak':>6} {'fraction':>8}")
    for name, test in (("|r| < 3 m (direct)", lambda r: abs(r) < 3.0), ("3-15 m", lambda r: 3.0 <= abs(r) <= 15.0),
                       ("r > 15 m (reflected)", lambda r: r > 15.0)):
        keys = [k for k in weak if test(residual[k])]
        n_weak = sum(weak[k] for k in keys)
        print(f"{name:>24} {len(keys):6d} {n_weak:6d} {n_weak / max(len(keys), 1):8.3f}")
    if at_fix is None:
        return
    # The second test: each epoch's weak signals against the fix of the others.
    late, tested, untested = {}, set(), 0
    weak_at = collections.defaultdict(set)  # epoch -> its weak satellites
    for (t, sat), w in weak.items():
        if w:
            weak_at[t].add(sat)
    for t in sorted(at_fix):
        candidates = weak_at[t]
        if not candidates:
            continue
        r = others_fix_residuals(at_fix[t], candidates)
        for sat in candidates:
            if sat in r:
                late[(t, sat)] = r[sat] >= late_m
                tested.add((t, sat))
            else:
                untested += 1
                late[(t, sat)] = True  # the C/N0 decides alone
    print(f"... and at least {late_m:g} m late against the fix of the others ({untested} weak signals untested, "
          f"kept weak)")
    print(f"{'residual at the truth':>24} {'n':>6} {'marked':>6} {'fraction':>8} {'weak tested':>11} "
          f"{'late of them':>12}")
    for name, test in (("|r| < 3 m (direct)", lambda r: abs(r) < 3.0), ("3-15 m", lambda r: 3.0 <= abs(r) <= 15.0),
                       ("r > 15 m (reflected)", lambda r: r > 15.0)):
        keys = [k for k in weak if test(residual[k])]
        n_marked = sum(weak[k] and late.get(k, False) for k in keys)
        n_tested = sum(k in tested for k in keys)
        n_late = sum(k in tested and late[k] for k in keys)
        print(f"{name:>24} {len(keys):6d} {n_marked:6d} {n_marked / max(len(keys), 1):8.3f} {n_tested:11d} "
              f"{n_late / max(n_tested, 1):12.3f}")
    if not strong_late:
        return
    # The strong signals, one at a time, against the fix of the others without the weak ones.
    strong_res = {}
    for t in sorted(at_fix):
        for sat, _, _, _ in at_fix[t]:
            if weak.get((t, sat), True):
                continue  # weak, or not decided
            r = others_fix_residuals(at_fix[t], weak_at[t] | {sat})
            if sat in r:
                strong_res[(t, sat)] = r[sat]
    print(f"strong signals (not weak) against the fix without the weak ones and themselves: {len(strong_res)} tested")
    print(f"{'residual at the truth':>24} {'n':>6} " + " ".join(f"{f'>= {m:g} m':>9}" for m in strong_late))
    for name, test in (("|r| < 3 m (direct)", lambda r: abs(r) < 3.0), ("3-15 m", lambda r: 3.0 <= abs(r) <= 15.0),
                       ("r > 15 m (reflected)", lambda r: r > 15.0)):
        keys = [k for k in strong_res if test(residual[k])]
        print(f"{name:>24} {len(keys):6d} " +
              " ".join(f"{sum(strong_res[k] >= m for k in keys) / max(len(keys), 1):9.3f}" for m in strong_late))


def cn0_fading(rows, direct_m=3.0, min_pass=20):
    """How the C/N0 of the direct signals (|residual at the truth| < direct_m)
    spreads: a least-squares fit a + b sqrt(sin el) (the simulator's LOS
    model) and the standard deviation about it; that deviation split into a
    per-satellite offset (the spread of each satellite's mean, satellites
    with at least min_pass values) and what varies within a satellite's
    pass; and the correlation of the within-pass part at lags of 1, 2, 5, 10
    and 30 s (the memory of a fading)."""
    direct = [r for r in rows if abs(r[4]) < direct_m]
    if len(direct) < 10:
        print(f"C/N0 fading: only {len(direct)} direct signals")
        return
    xs = [math.sqrt(max(math.sin(math.radians(r[2])), 0.0)) for r in direct]
    ys = [r[3] for r in direct]
    mx, my = statistics.mean(xs), statistics.mean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    a = my - b * mx
    res = [y - (a + b * x) for x, y in zip(xs, ys)]
    per = collections.defaultdict(dict)  # sat -> tow -> residual about the fit
    for r, e in zip(direct, res):
        per[r[1]][round(float(r[0]), 3)] = e
    passes = {s: v for s, v in per.items() if len(v) >= min_pass}
    means = {s: statistics.mean(v.values()) for s, v in passes.items()}
    within = [e - means[s] for s, v in passes.items() for e in v.values()]
    print(f"C/N0 fading of {len(direct)} direct signals (|r| < {direct_m:g} m): fit {a:.1f} + {b:.1f} sqrt(sin el) "
          f"dB-Hz (horizon {a:.1f}, zenith {a + b:.1f}), std about it {statistics.pstdev(res):.2f} dB")
    if len(means) < 2 or not within:
        return
    print(f"  per-satellite offset std {statistics.pstdev(means.values()):.2f} dB ({len(means)} satellites with "
          f">= {min_pass} values), within a pass std {statistics.pstdev(within):.2f} dB")
    var = statistics.pvariance(within)
    for lag in (1, 2, 5, 10, 30):
        prod = [(e - means[s]) * (v[round(t + lag, 3)] - means[s])
                for s, v in passes.items() for t, e in v.items() if round(t + lag, 3) in v]
        if len(prod) >= 10 and var > 0:
            print(f"  correlation at {lag:2d} s: {statistics.mean(prod) / var:5.2f} ({len(prod)} pairs)")


if __name__ == "__main__":
    main()
