#!/usr/bin/env python3
"""Heights of a solve run (or a truth file) above the geoid: is the fix on the road or under the sea?

  scripts/geoid_height.py DIR/<mode>.csv [more.csv ...] [--truth=TRUTH.csv] [--grid=GTX]

For each skygraph_solve epoch file (docs/skygraph_solve.md: lat_deg, lon_deg,
height_m, the WGS84 ellipsoidal height of the antenna) and for a truth file
(`GPSweek,TOW,lat,lon,h` or the log layout's truth.csv `gps_week,gps_tow_s,
lat_deg,lon_deg,height_m`) it prints the geoid undulation N of EGM96 (bilinear in the
15' grid of PROJ's proj-data, /usr/share/proj/egm96_15.gtx), the median and
5th and 95th percentiles of H = h - N over the epochs (h the ellipsoidal
height; H the height above the geoid, about mean sea level) and, with a
truth file, the median of h - h_truth over the epochs it covers. A car's antenna is about
1.5-2 m above the road: a run whose H is below that is below sea level.
With --truth the runs are taken over the truth's time span only.
"""
import argparse
import csv
import math
import os
import statistics
import struct
import sys


def read_gtx(path):
    with open(path, 'rb') as f:
        header = f.read(40)
        if len(header) != 40:
            sys.exit(f'{path}: not a GTX grid (short header)')
        lat0, lon0, dlat, dlon = struct.unpack('>4d', header[:32])
        rows, cols = struct.unpack('>2i', header[32:])
        data = f.read()
    if len(data) != 4 * rows * cols:
        sys.exit(f'{path}: {len(data)} bytes of data, expected {4 * rows * cols}')
    return lat0, lon0, dlat, dlon, rows, cols, data


def undulation(grid, lat, lon):
    lat0, lon0, dlat, dlon, rows, cols, data = grid
    while lon < lon0:
        lon += 360.0
    r, c = (lat - lat0) / dlat, (lon - lon0) / dlon
    i, j = min(max(int(r), 0), rows - 2), min(max(int(c), 0), cols - 2)
    fr, fc = r - i, c - j

    def v(a, b):
        return struct.unpack('>f', data[4 * (a * cols + b):4 * (a * cols + b) + 4])[0]

    return (v(i, j) * (1 - fr) * (1 - fc) + v(i + 1, j) * fr * (1 - fc) + v(i, j + 1) * (1 - fr) * fc +
            v(i + 1, j + 1) * fr * fc)


def read_points(path):
    """(tow, lat, lon, h) rows of a solve epoch csv, a log truth.csv or a headerless GPSweek,TOW,lat,lon,h file."""
    pts = []
    with open(path, newline='') as f:
        first = f.readline()
        f.seek(0)
        if first[:1].isdigit():  # headerless truth (UrbanNav groundTruth_*.csv)
            for n, row in enumerate(csv.reader(f), 1):
                try:
                    pts.append((float(row[1]), float(row[2]), float(row[3]), float(row[4])))
                except (ValueError, IndexError):
                    print(f'{path}:{n}: skipped (expected GPSweek,TOW,lat,lon,h)', file=sys.stderr)
            return pts
        reader = csv.DictReader(f)
        need = {'gps_tow_s', 'lat_deg', 'lon_deg', 'height_m'}
        if not need <= set(reader.fieldnames or []):
            sys.exit(f'{path}: needs the columns gps_tow_s, lat_deg, lon_deg, height_m')
        for n, row in enumerate(reader, 2):
            if row.get('usable', '1') != '1':
                continue
            try:
                p = (float(row['gps_tow_s']), float(row['lat_deg']), float(row['lon_deg']), float(row['height_m']))
            except ValueError:
                print(f'{path}:{n}: skipped (not a number)', file=sys.stderr)
                continue
            if all(math.isfinite(x) for x in p):
                pts.append(p)
    return pts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('files', nargs='*')
    ap.add_argument('--truth', action='append', default=[])
    ap.add_argument('--grid', default='/usr/share/proj/egm96_15.gtx')
    a = ap.parse_args()
    if not os.path.isfile(a.grid):
        sys.exit(f'{a.grid}: no geoid grid (Debian package proj-data)')
    grid = read_gtx(a.grid)
    print(f'{"file":48s} {"epochs":>6s} {"N (m)":>7s} {"H median":>9s} {"H p5":>7s} {"H p95":>7s} {"h - truth":>10s}')
    span, truth_h = None, {}
    for path in a.truth + a.files:
        pts = read_points(path)
        if path in a.truth:
            lo, hi = min(p[0] for p in pts), max(p[0] for p in pts)
            span = (min(lo, span[0]), max(hi, span[1])) if span else (lo, hi)
            truth_h.update({round(p[0]): p[3] for p in pts})
        elif span:
            pts = [p for p in pts if span[0] - 0.5 <= p[0] <= span[1] + 0.5]
        if not pts:
            print(f'{path}: no usable epoch', file=sys.stderr)
            continue
        lat = statistics.median(p[1] for p in pts)
        lon = statistics.median(p[2] for p in pts)
        n = undulation(grid, lat, lon)
        heights = sorted(p[3] - undulation(grid, p[1], p[2]) for p in pts)
        q = lambda f: heights[min(len(heights) - 1, int(f * len(heights)))]
        dh = [p[3] - truth_h[round(p[0])] for p in pts if round(p[0]) in truth_h] if path not in a.truth else []
        name = os.path.basename(os.path.dirname(path)) + '/' + os.path.basename(path)
        print(f'{name:48s} {len(pts):6d} {n:7.2f} {statistics.median(heights):9.2f} {q(0.05):7.2f} {q(0.95):7.2f} '
              + (f'{statistics.median(dh):10.2f}' if dh else f'{"":10s}'))
    print('N: the grid\'s geoid undulation (EGM96 by default) at the median position; H = h - N per epoch (metres above the geoid); '
          'h - truth: median over the epochs with truth')

if __name__ == '__main__':
    main()
