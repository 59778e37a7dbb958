#!/usr/bin/env python3
"""Writes the small seed inputs of the fuzz targets that the project writes
itself (test/fuzz/fuzz_<name>/seed_*): one short, valid file per format
variant, with made-up but physically plausible values (no bytes from any
data set). Regression inputs (crash-*, timeout-*, leak-*, ...) in the same
folders are kept. Usage: python3 scripts/fuzz_seeds.py
The pipeline target's seeds (fuzz_pipeline/seed_sim_*.obs) must match its
real navigation file: they are skygraph_simulate's obs.rnx, written by
  build/apps/skygraph_simulate --scenario=config/scenarios/open_sky.flags \
    --nav=../shared/data/gnss/hk_tst_ublox_m8t_20190428/hksc1180.19n \
    --set="duration_s=4|lidar=false|systems=G|start_gps_week=2051|start_gps_tow_s=46800" --out=LOG
(and with hksc1180.19b, systems=C for seed_sim_beidou.obs)."""
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "fuzz")


def write(target, name, data):
    d = os.path.join(ROOT, "fuzz_" + target)
    os.makedirs(d, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(d, "seed_" + name), mode) as f:
        f.write(data)


def H(content, label):
    return content.ljust(60)[:60] + label + "\n"


def F(v):
    return " " * 16 if v is None else "%14.3f  " % v


def D(v):
    """RINEX navigation field: D19.12 written with an E."""
    s = "%.12E" % v
    mant, exp = s.split("E")
    e = int(exp)
    return ("%s%sE%+03d" % ("" if v < 0 else " ", mant, e)).rjust(19)


# ---------------------------------------------------------------- observation
def obs2():
    s = H("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE")
    s += H("SKYGRAPH", "MARKER NAME")
    s += H("  -2418000.0000  5385000.0000  2405000.0000", "APPROX POSITION XYZ")
    s += H("        1.5000        0.0000        0.0000", "ANTENNA: DELTA H/E/N")
    s += H("     5    C1    P2    L1    D1    S1", "# / TYPES OF OBSERV")
    s += H("     1.000", "INTERVAL")
    s += H("  2019     4    28     4     0    0.0000000     GPS", "TIME OF FIRST OBS")
    s += H("", "END OF HEADER")
    for k in range(3):
        sats = ["G01", "G03", "G08"]
        s += " 19  4 28  4  0%11.7f  0%3d%s\n" % (float(k), len(sats), "".join(sats))
        for i, _ in enumerate(sats):
            vals = [21000000.0 + 1e5 * i + k, None, 110000000.0 + k, -1000.5 + i, 44.0 + i]
            s += (F(vals[0]) + F(vals[1]) + F(vals[2]) + F(vals[3]) + F(vals[4])).rstrip() + "\n"
    s += " 19  4 28  4  0  3.0000000  4  1\n" + H("event comment", "COMMENT")
    return s


def obs3(version, mixed=True):
    s = H("%9s           OBSERVATION DATA    M" % version, "RINEX VERSION / TYPE")
    s += H("SKYGRAPH", "MARKER NAME")
    s += H("  -2418000.0000  5385000.0000  2405000.0000", "APPROX POSITION XYZ")
    s += H("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES")
    if mixed:
        s += H("C    4 C2I L2I D2I S2I", "SYS / # / OBS TYPES")
        s += H("E    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES")
        s += H("R    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES")
        s += H(" 2 R01  1 R02 -4", "GLONASS SLOT / FRQ #")
    s += H("     1.000", "INTERVAL")
    s += H("  2019     4    28     4     0    0.0000000     GPS", "TIME OF FIRST OBS")
    s += H("", "END OF HEADER")
    sats = ["G01", "G03", "C07", "E11", "R01"] if mixed else ["G01", "G03"]
    for k in range(3):
        s += "> 2019 04 28 04 00%11.7f  0%3d\n" % (float(k), len(sats))
        for i, sat in enumerate(sats):
            s += sat + F(21000000.0 + 1e5 * i + k) + F(110000000.0 + k) + F(-1000.5) + F(40.0 + i) + "\n"
    return s


write("rinex_obs", "v211_gps.rnx", obs2())
write("rinex_obs", "v304_mixed.rnx", obs3("3.04"))
write("rinex_obs", "v305_gps.rnx", obs3("3.05", mixed=False))
write("rinex_obs", "v400_mixed.rnx", obs3("4.00"))

# ----------------------------------------------------------------- navigation
KEPLER = [  # a plausible GPS-like message (IS-GPS-200 order)
    [45.0, -30.0, 4.5e-9, 1.2],              # IODE Crs Delta n M0
    [-1.5e-6, 0.01, 8.0e-6, 5153.7],          # Cuc e Cus sqrt(A)
    [14400.0, 1.0e-8, -1.5, -2.0e-8],         # Toe Cic OMEGA0 Cis
    [0.96, 200.0, 0.8, -8.0e-9],              # i0 Crc omega OMEGADOT
    [3.0e-10, 1.0, 2051.0, 0.0],              # IDOT codes week L2P
    [2.0, 0.0, -1.0e-8, 45.0],                # accuracy health TGD IODC
    [7200.0, 4.0, 0.0, 0.0],                  # ttr fit
]


def orbit_lines(rows, indent):
    return "".join(" " * indent + "".join(D(v) for v in row) + "\n" for row in rows)


def nav2_gps():
    s = H("     2.11           N: GPS NAV DATA", "RINEX VERSION / TYPE")
    s += H("    0.1118D-07  0.7451D-08 -0.5960D-07 -0.5960D-07", "ION ALPHA")
    s += H("    0.1126D+06  0.0000D+00 -0.2621D+06  0.1966D+06", "ION BETA")
    s += H("    18", "LEAP SECONDS")
    s += H("", "END OF HEADER")
    for prn in (1, 3):
        s += "%2d 19  4 28  4  0  0.0%s%s%s\n" % (prn, D(1.2e-4), D(-1.1e-12), D(0.0))
        s += orbit_lines(KEPLER, 3)
    return s


def nav2_glonass():
    s = H("     2.11           G: GLONASS NAV DATA", "RINEX VERSION / TYPE")
    s += H("    18", "LEAP SECONDS")
    s += H("", "END OF HEADER")
    s += " 1 19  4 28  3 45  0.0%s%s%s\n" % (D(3.5e-5), D(0.0), D(13500.0))
    s += orbit_lines([[12000.0, -1.5, 0.0, 0.0], [-8000.0, 2.0, 0.0, 1.0], [21000.0, 1.2, 0.0, 0.0]], 3)
    return s


def nav3_mixed(version="3.04"):
    s = H("%9s           N: GNSS NAV DATA    M: Mixed" % version, "RINEX VERSION / TYPE")
    s += H("GPSA   1.1176E-08  7.4506E-09 -5.9605E-08 -5.9605E-08", "IONOSPHERIC CORR")
    s += H("GPSB   1.1264E+05  0.0000E+00 -2.6214E+05  1.9661E+05", "IONOSPHERIC CORR")
    s += H("BDSA   1.3970E-08  5.9605E-08 -4.7684E-07  4.7684E-07", "IONOSPHERIC CORR")
    s += H("BDSB   1.0650E+05 -9.8304E+04 -6.5536E+05  1.9661E+06", "IONOSPHERIC CORR")
    s += H("    18", "LEAP SECONDS")
    s += H("", "END OF HEADER")
    s += "G01 2019 04 28 04 00 00" + D(1.2e-4) + D(-1.1e-12) + D(0.0) + "\n" + orbit_lines(KEPLER, 4)
    gal = [row[:] for row in KEPLER]
    gal[1][3] = 5440.6
    gal[4][1] = 517.0
    s += "E11 2019 04 28 04 00 00" + D(-5.0e-4) + D(1.0e-12) + D(0.0) + "\n" + orbit_lines(gal, 4)
    bds = [row[:] for row in KEPLER]
    bds[1][3] = 5282.6
    bds[2][0] = 14386.0
    bds[4][2] = 695.0
    s += "C07 2019 04 28 04 00 00" + D(2.0e-4) + D(3.0e-11) + D(0.0) + "\n" + orbit_lines(bds, 4)
    s += "R01 2019 04 28 03 45 00" + D(3.5e-5) + D(0.0) + D(13500.0) + "\n"
    s += orbit_lines([[12000.0, -1.5, 0.0, 0.0], [-8000.0, 2.0, 0.0, 1.0], [21000.0, 1.2, 0.0, 0.0]], 4)
    return s


def nav4():
    s = H("     4.00           NAVIGATION DATA     M", "RINEX VERSION / TYPE")
    s += H("    18", "LEAP SECONDS")
    s += H("", "END OF HEADER")
    s += "> EPH G01 LNAV\n"
    s += "G01 2019 04 28 04 00 00" + D(1.2e-4) + D(-1.1e-12) + D(0.0) + "\n" + orbit_lines(KEPLER, 4)
    s += "> ION G01 LNAV 2019 04 28 04 00 00\n"
    s += "    " + D(1.1e-8) + D(7.4e-9) + D(-5.9e-8) + D(-5.9e-8) + "\n"
    s += "    " + D(1.1e5) + D(0.0) + D(-2.6e5) + D(1.9e5) + "\n"
    s += "> EPH R01 FDMA\n"
    s += "R01 2019 04 28 03 45 00" + D(3.5e-5) + D(0.0) + D(13500.0) + "\n"
    s += orbit_lines([[12000.0, -1.5, 0.0, 0.0], [-8000.0, 2.0, 0.0, 1.0], [21000.0, 1.2, 0.0, 0.0],
                      [0.0, 0.0, 0.0, 0.0]], 4)
    return s


write("rinex_nav", "v211_gps.nav", nav2_gps())
write("rinex_nav", "v211_glonass.nav", nav2_glonass())
write("rinex_nav", "v304_mixed.nav", nav3_mixed())
write("rinex_nav", "v400_mixed.nav", nav4())


# ------------------------------------------------------------ SP3 and clocks
def sp3(version):
    s = "#%sP2019  4 28  0  0  0.00000000      12 ORBIT IGS14 HLM  SKY\n" % version
    s += "## 2051      0.00000000   900.00000000 58601 0.0000000000000\n"
    s += "+    3   G01G03R01" + "  0" * 14 + "\n"
    s += "%c G  cc GPS ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n"
    s += "/* made-up orbits for the fuzz seeds\n"
    for k in range(12):
        s += "*  2019  4 28 %2d %2d  0.00000000\n" % (k * 15 // 60, k * 15 % 60)
        for i, sat in enumerate(("G01", "G03", "R01")):
            x = 15000.0 + 100.0 * k + 10.0 * i
            s += "P%s%14.6f%14.6f%14.6f%14.6f\n" % (sat, x, -20000.0 + 50.0 * k, 8000.0 - 30.0 * k,
                                                  120.5 + 0.001 * k if i != 1 else 999999.999999)
    return s + "EOF\n"


write("sp3", "c.sp3", sp3("c"))
write("sp3", "d.sp3", sp3("d"))


def clock(version):
    s = H("%9s           C                   G" % version, "RINEX VERSION / TYPE")
    s += H("GPS", "TIME SYSTEM ID")
    s += H("     2    AS    AR", "# / TYPES OF DATA")
    s += H("", "END OF HEADER")
    for k in range(4):
        sec = 30.0 * k
        s += "AS G01  2019 04 28 00 %02d %9.6f  2    1.234567890123E-04  1.0E-11\n" % (int(sec // 60), sec % 60)
        s += "AS R01  2019 04 28 00 %02d %9.6f  1   -5.000000000000E-05\n" % (int(sec // 60), sec % 60)
        s += "AR HKKS 2019 04 28 00 %02d %9.6f  1    1.0E-09\n" % (int(sec // 60), sec % 60)
    return s


write("rinex_clock", "v300.clk", clock("3.00"))
write("rinex_clock", "v204.clk", clock("2.04"))

# ------------------------------------------------------------------------ PCD
POINTS = [(5.0, 1.0, -1.5, 10.0, 3, 0.001), (5.5, 1.2, 0.5, 20.0, 4, 0.002),
          (-7.0, 2.0, 1.0, 30.0, 5, 0.05), (12.0, -3.0, 2.5, 40.0, 6, 0.09)]


def pcd_header(fields, sizes, types, n, data):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n"
            "WIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" %
            (" ".join(fields), " ".join(map(str, sizes)), " ".join(types), " ".join("1" * len(fields)), n, n, data))


def pcd_ascii():
    s = pcd_header(["x", "y", "z", "intensity"], [4] * 4, ["F"] * 4, len(POINTS), "ascii")
    return s + "".join("%g %g %g %g\n" % p[:4] for p in POINTS)


def pcd_binary():
    h = pcd_header(["x", "y", "z", "intensity", "ring", "time"], [4, 4, 4, 4, 2, 4], ["F", "F", "F", "F", "U", "F"],
                   len(POINTS), "binary").encode()
    return h + b"".join(struct.pack("<ffffHf", *p) for p in POINTS)


def pcd_binary_double():
    h = pcd_header(["x", "y", "z"], [8, 8, 8], ["F", "F", "F"], len(POINTS), "binary").encode()
    return h + b"".join(struct.pack("<ddd", *p[:3]) for p in POINTS)


def lzf_literals(raw):
    """An LZF stream of literal runs only (control byte = run length - 1, at most 32)."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_compressed():
    h = pcd_header(["x", "y", "z", "intensity"], [4] * 4, ["F"] * 4, len(POINTS), "binary_compressed").encode()
    soa = b"".join(struct.pack("<%df" % len(POINTS), *[p[j] for p in POINTS]) for j in range(4))
    comp = lzf_literals(soa)
    return h + struct.pack("<II", len(comp), len(soa)) + comp


write("pcd", "ascii.pcd", pcd_ascii())
write("pcd", "binary_ring_time.pcd", pcd_binary())
write("pcd", "binary_float64.pcd", pcd_binary_double())
write("pcd", "binary_compressed.pcd", pcd_compressed())

# ----------------------------------------------------------- log layout CSVs
write("lidar_index", "index.csv", "gps_week,gps_tow_s,file\n2051,46701.000,scan_000000.pcd\n"
      "2051,46702.000,scan_000001.pcd\n2051,46703.000,/abs/scan_000002.pcd\n")
write("pose", "pose.csv", "gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg\n2051,46701.0,0.5,-1.0,90.0\n"
      "2051,46702.0,0.6,-1.1,91.5\n# comment\n2051,46703.5,0.4,-0.9,93.0\n")
write("truth", "truth.csv", "gps_week,gps_tow_s,lat_deg,lon_deg,height_m\n2051,46701,22.301600,114.171800,5.0\n"
      "2051,46702,22.301610,114.171830,5.1\n2051,46703,22.301625,114.171860,5.1\n")
write("truth", "graphgnsslib_space.csv", "2051 46701 22.3016 114.1718 5.0\n2051 46702 22.30161 114.17183 5.1\n")
write("los_marks", "nlos.csv", "gps_week,gps_tow_s,sat,state,reason\n2051,46701.000,G23,nlos,bus 0 edge +12.3 deg\n"
      "2051,46701.000,C07,los,clear\n2051,46702.000,G26,near_boundary,\n")
write("los_marks", "blocked.csv", "gps_week,gps_tow_s,sat\n2051,46701,G23\n2051,46701,C07\n2051,46703,G05\n")
write("rig_flags", "rig.flags", "# rig of the fuzz seed\n--antenna_in_lidar_m=0.0,0.0,0.35\n--static_heading_deg=92.5\n"
      "--lidar_model=HDL-32E\n--ego_box_m=-1,-1,-2,3,1,0\n--lidar_rate_hz=10\n--unknown_flag=1 # ignored\n")


# ---------------------------------------------------------------- RTKLIB .pos
write("rtklib_pos", "xyz.pos",
      "% program   : skygraph\n%  GPST                  x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)"
      "   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
      "2051  46701.000  -2418000.1000   5385000.2000   2405000.3000   5   8   1.2000   2.3000   1.1000   0.1000"
      "   0.2000   0.3000   0.00    0.0\n"
      "2051  46702.000  -2418001.1000   5385001.2000   2405001.3000   5   9   1.2000   2.3000   1.1000   0.1000"
      "   0.2000   0.3000   0.00    0.0\n")
write("rtklib_pos", "llh_calendar.pos",
      "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)"
      "  sdeu(m)  sdun(m) age(s)  ratio\n"
      "2019/04/28 12:58:21.000   22.301600000  114.171800000     5.0000   5   8   1.0000   1.0000   2.0000   0.0000"
      "   0.0000   0.0000   0.00    0.0\n")

# ------------------------------------------------------------------ scenarios
SCENARIOS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config", "scenarios")
for name in sorted(os.listdir(SCENARIOS)):
    with open(os.path.join(SCENARIOS, name)) as f:
        write("scenario", name, f.read())
