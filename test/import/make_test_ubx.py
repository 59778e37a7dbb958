#!/usr/bin/env python3
"""Writes a u-blox UBX file for the convbin test of skygraph_import
(test/import/import_test.cc) from real data, since no raw u-blox log is among
the shared data sets:

  make_test_ubx.py OBS_RINEX3 GPS_NAV_RINEX3 EPOCHS OUT.ubx

  RXM-RAWX (0x02 0x15): one message per epoch of the first EPOCHS epochs of
      the observation file (the UrbanNav u-blox M8T drive, itself converted
      from u-blox raw data by RTKLIB): rcvTow/week of the epoch, per GPS and
      BeiDou satellite prMes = C1C/C2I (m), cpMes = L1C/L2I (cycles), doMes =
      D1C/D2I (Hz, float32), cno = S1C/S2I (dB-Hz), trkStat = pr valid | cp
      valid (when the file has a phase) | half cycle valid, locktime growing
      from 0 at a satellite's first epoch (the layout of u-blox's M8 receiver
      description, protocol 15-23, version 0).
  RXM-SFRBX (0x02 0x13): subframes 1, 2 and 3 of every GPS ephemeris of the
      navigation file whose toc lies in 12:00-14:00 GPST: the fields of
      IS-GPS-200 20.3.3.3 at their scale factors, TLM preamble 0x8B, HOW with
      the TOW count (subframe 1: the file's transmission time / 6, the time
      RTKLIB reads back as the transmission time) and the subframe id, parity bits D25-D30 computed
      as in IS-GPS-200 Table 20-XIV; each word in bits 29..0 of a uint32 with
      D29*/D30* of the previous word in bits 31..30 (data bits in source
      polarity, as RTKLIB reads them).
Every message carries its Fletcher checksum (CK_A, CK_B).
"""
import math
import struct
import sys

PI = 3.1415926535897932


def ubx(cls, mid, payload):
    body = bytes([cls, mid]) + struct.pack('<H', len(payload)) + payload
    a = b = 0
    for x in body:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return b'\xb5\x62' + body + bytes([a, b])


def read_obs(path, max_epochs):
    """[(week, tow, [(sys, prn, pr, cp, dop, snr)])] of a RINEX 3 file on 2019-04-28 (a Sunday: tow = seconds of day)."""
    epochs = []
    with open(path) as f:
        for line in f:
            if line.startswith('END OF HEADER', 60):
                break
        lines = f.read().split('\n')
    i = 0
    while i < len(lines) and len(epochs) < max_epochs:
        line = lines[i]
        i += 1
        if not line.startswith('> '):
            continue
        y, mo, d, h, mi, s = line[2:29].split()
        flag, n = int(line[29:32]), int(line[32:35])
        if flag > 1:  # event records
            i += n
            continue
        assert (int(y), int(mo), int(d)) == (2019, 4, 28), line
        tow = int(h) * 3600 + int(mi) * 60 + float(s)
        sats = []
        for sat_line in lines[i:i + n]:
            def field(k):
                text = sat_line[3 + 16 * k:3 + 16 * k + 14].strip()
                return float(text) if text else None
            sats.append((sat_line[0], int(sat_line[1:3]), field(0), field(1), field(2), field(3)))
        i += n
        epochs.append((2051, tow, sats))
    return epochs


def rawx(week, tow, sats, first_seen_ms):
    meas = b''
    count = 0
    for sys_letter, prn, pr, cp, dop, snr in sats:
        if pr is None or sys_letter not in 'GC':
            continue
        gnss = 0 if sys_letter == 'G' else 3
        key = (gnss, prn)
        now_ms = int(round(tow * 1000))
        first_seen_ms.setdefault(key, now_ms)
        lock_ms = min(now_ms - first_seen_ms[key], 65535)
        trk = 0x01 | 0x04 | (0x02 if cp else 0)
        meas += struct.pack('<ddfBBBBHBBBBBB', pr, cp or 0.0, dop or 0.0, gnss, prn, 0, 0, lock_ms,
                            int(round(snr or 0)), 3, 1, 3, trk, 0)
        count += 1
    head = struct.pack('<dHbBBBBB', tow, week, 18, count, 0x01, 0, 0, 0)
    return ubx(0x02, 0x15, head + meas)


def read_gps_nav(path):
    """GPS ephemerides of a RINEX 3 navigation file: dicts of the RINEX fields."""
    recs = []
    with open(path) as f:
        for line in f:
            if line.startswith('END OF HEADER', 60):
                break
        lines = f.read().split('\n')

    def num(text):
        text = text.strip().replace('D', 'E')
        return float(text) if text else 0.0
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.startswith('G'):
            i += 1
            continue
        vals = [num(line[23 + 19 * k:42 + 19 * k]) for k in range(3)]
        for cont in lines[i + 1:i + 8]:
            vals += [num(cont[4 + 19 * k:23 + 19 * k]) for k in range(4)]
        y, mo, d, h, mi, s = (int(x) for x in line[4:23].split())
        names = ['af0', 'af1', 'af2', 'iode', 'crs', 'deln', 'm0', 'cuc', 'e', 'cus', 'sqrta', 'toe', 'cic', 'omg0',
                 'cis', 'i0', 'crc', 'omg', 'omgd', 'idot', 'l2codes', 'week', 'l2p', 'ura', 'health', 'tgd', 'iodc',
                 'ttr', 'fit']
        rec = dict(zip(names, vals))
        rec['prn'] = int(line[1:3])
        rec['toc_sod'] = (y, mo, d, h * 3600 + mi * 60 + s)
        recs.append(rec)
        i += 8
    return recs


class Bits:
    def __init__(self):
        self.bits = []

    def put(self, value, n, signed=False):
        v = int(value)
        if signed:
            assert -(1 << (n - 1)) <= v < (1 << (n - 1)), (value, n)
            v &= (1 << n) - 1
        else:
            assert 0 <= v < (1 << n), (value, n)
        self.bits += [(v >> (n - 1 - k)) & 1 for k in range(n)]


def q(value, scale):
    return int(round(value / scale))


def parity(d, d29s, d30s):
    """D25..D30 of IS-GPS-200 Table 20-XIV for source bits d[1..24] (d[0] unused)."""
    def x(*idx):
        v = 0
        for k in idx:
            v ^= d[k]
        return v
    return [d29s ^ x(1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23),
            d30s ^ x(2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24),
            d29s ^ x(1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22),
            d30s ^ x(2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23),
            d30s ^ x(1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24),
            d29s ^ x(3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24)]


def words_of(bits):
    """Ten 30-bit words with parity; the two t bits of words 2 and 10 make D29 = D30 = 0."""
    out = []
    d29s = d30s = 0
    for w in range(10):
        d = [0] + bits[24 * w:24 * w + 24]
        if w in (1, 9):
            for t1 in (0, 1):
                for t2 in (0, 1):
                    d[23], d[24] = t1, t2
                    p = parity(d, d29s, d30s)
                    if p[4] == 0 and p[5] == 0:
                        break
                else:
                    continue
                break
        p = parity(d, d29s, d30s)
        word = 0
        for b in d[1:] + p:
            word = (word << 1) | b
        out.append((d29s << 31) | (d30s << 30) | word)
        d29s, d30s = p[4], p[5]
    return out


def subframes(e):
    """Subframes 1-3 of one ephemeris, as 240-bit lists (t bits of words 2 and 10 left 0)."""
    ura_index = 0 if e['ura'] <= 2.4 else next(k for k, v in enumerate(
        [2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0])
        if e['ura'] <= v)
    iodc = int(e['iodc'])
    ttr = int(e['ttr'])
    out = []
    for sf in (1, 2, 3):
        b = Bits()
        b.put(0x8B, 8)
        b.put(0, 14)
        b.put(0, 2)
        tow_count = (ttr // 6 + sf - 1) % 100800  # subframe 1: the file's transmission time (RTKLIB's ttr)
        b.put(tow_count, 17)
        b.put(0, 1)
        b.put(0, 1)
        b.put(sf, 3)
        b.put(0, 2)
        if sf == 1:
            b.put(int(e['week']) % 1024, 10)
            b.put(int(e['l2codes']), 2)
            b.put(ura_index, 4)
            b.put(int(e['health']), 6)
            b.put(iodc >> 8, 2)
            b.put(int(e['l2p']), 1)
            b.put(0, 23)
            b.put(0, 24)
            b.put(0, 24)
            b.put(0, 16)
            b.put(q(e['tgd'], 2 ** -31), 8, True)
            b.put(iodc & 0xFF, 8)
            b.put(q(e['toc_sow'], 16), 16)
            b.put(q(e['af2'], 2 ** -55), 8, True)
            b.put(q(e['af1'], 2 ** -43), 16, True)
            b.put(q(e['af0'], 2 ** -31), 22, True)
            b.put(0, 2)
        elif sf == 2:
            b.put(int(e['iode']), 8)
            b.put(q(e['crs'], 2 ** -5), 16, True)
            b.put(q(e['deln'] / PI, 2 ** -43), 16, True)
            b.put(q(e['m0'] / PI, 2 ** -31), 32, True)
            b.put(q(e['cuc'], 2 ** -29), 16, True)
            b.put(q(e['e'], 2 ** -33), 32)
            b.put(q(e['cus'], 2 ** -29), 16, True)
            b.put(q(e['sqrta'], 2 ** -19), 32)
            b.put(q(e['toe'], 16), 16)
            b.put(0, 1)  # fit interval flag: 4 hours
            b.put(0, 5)
            b.put(0, 2)
        else:
            b.put(q(e['cic'], 2 ** -29), 16, True)
            b.put(q(e['omg0'] / PI, 2 ** -31), 32, True)
            b.put(q(e['cis'], 2 ** -29), 16, True)
            b.put(q(e['i0'] / PI, 2 ** -31), 32, True)
            b.put(q(e['crc'], 2 ** -5), 16, True)
            b.put(q(e['omg'] / PI, 2 ** -31), 32, True)
            b.put(q(e['omgd'] / PI, 2 ** -43), 24, True)
            b.put(int(e['iode']), 8)
            b.put(q(e['idot'] / PI, 2 ** -43), 14, True)
            b.put(0, 2)
        assert len(b.bits) == 240
        out.append(b.bits)
    return out


def sfrbx(prn, bits):
    payload = struct.pack('<BBBBBBBB', 0, prn, 0, 0, 10, 0, 2, 0)
    for w in words_of(bits):
        payload += struct.pack('<I', w)
    return ubx(0x02, 0x13, payload)


def main(argv):
    if len(argv) != 5:
        sys.stderr.write(__doc__)
        return 2
    obs, nav, n_epochs, out = argv[1], argv[2], int(argv[3]), argv[4]
    data = b''
    n_eph = 0
    for e in read_gps_nav(nav):
        y, mo, d, sod = e['toc_sod']
        if (y, mo, d) != (2019, 4, 28) or not 12 * 3600 <= sod <= 14 * 3600:
            continue
        e['toc_sow'] = sod  # 2019-04-28 is the first day of GPS week 2051
        for bits in subframes(e):
            data += sfrbx(e['prn'], bits)
        n_eph += 1
    first_seen = {}
    epochs = read_obs(obs, n_epochs)
    for week, tow, sats in epochs:
        data += rawx(week, tow, sats, first_seen)
    with open(out, 'wb') as f:
        f.write(data)
    print('%d epochs, %d GPS ephemerides' % (len(epochs), n_eph))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
