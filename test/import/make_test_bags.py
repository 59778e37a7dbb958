#!/usr/bin/env python3
"""Writes the ROS 1 bags of the import tests (test/import/import_test.cc) with
Debian's python3-rosbag, from scans the test has read with perception::ReadScan
and written as binary PCD (x y z intensity [ring] [time]).

  make_test_bags.py layouts SCANS_DIR TRUTH_CSV OUT_DIR
      layouts.bag: /velodyne_points (Velodyne XYZIRT float32 with padding,
      float64, big-endian, organized with NaN returns and a padded row_step),
      /os_cloud_node/points (Ouster-like: uint32 `t` ns, uint8 ring, uint16
      intensity, padded point_step), a truth track from the real SPAN truth
      on /novatel_data/inspvax (novatel_msgs/INSPVAX), /fix (NavSatFix),
      /navpvt (ublox_msgs/NavPVT), /odom (nav_msgs/Odometry), /pose
      (geometry_msgs/PoseStamped).
  make_test_bags.py errors SCANS_DIR OUT_DIR
      errors.bag: an unknown message type, a definition without `latitude`,
      a definition whose nested type is not defined, a NavSatFix cut short,
      a PointCloud2 whose data is shorter than width*height*point_step.
  make_test_bags.py demo SCANS_DIR TRUTH_CSV OBS_FILE OUT_DIR
      demo.bag: the real AV2 scan (a bus beside the car) and the real KITTI
      scan, with their stamps moved onto epochs of the UrbanNav observation
      file, and the SPAN truth of those seconds on /novatel_data/inspvax.

Times: GPST = UTC + 18 s (2019). ROS stamps are UTC; NovAtel headers carry
GPS week and milliseconds. The conventions shared with the C++ test are the
constants below.
"""
import io
import math
import struct
import sys

import genpy
import genpy.dynamic
import rosbag
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import NavSatFix, NavSatStatus, PointCloud2, PointField

GPS_EPOCH_UNIX = 315964800
LEAP_S = 18
WEEK = 2051
SCAN_MIDDLE_TOW0 = 46710.0  # /velodyne_points scan k has its middle at TOW0 + k (GPST)
OUSTER_MIDDLE_TOW = 46720.25
UNDULATION_M = -2.5         # INSPVAX altitude = height - undulation
TRUTH_ROWS = 20             # first rows of the truth file written
LATENCY_S = 0.02            # record time - stamp

# novatel_msgs (ros-drivers/novatel_span_driver) and ublox_msgs layouts, as a
# bag's connection header carries them (comments and most constants left out).
COMMON_HEADER = """uint16 id
uint8 msg_type
uint8 port_addr
uint16 length
uint16 sequence
uint8 idle_time
uint8 time_status
uint16 gps_week
uint32 gps_week_seconds
uint32 receiver_status
uint32 RECEIVER_STATUS_ERROR=1
uint16 reserved
uint16 software_version
"""
INSPVAX = """# message 1465
novatel_msgs/CommonHeader header
uint32 ins_status
uint32 INS_STATUS_SOLUTION_GOOD=3
uint32 position_type
float64 latitude
float64 longitude
float64 altitude
float32 undulation
float64 north_velocity
float64 east_velocity
float64 up_velocity
float64 roll
float64 pitch
float64 azimuth
float32 latitude_std
float32 longitude_std
float32 altitude_std
float32 north_velocity_std
float32 east_velocity_std
float32 up_velocity_std
float32 roll_std
float32 pitch_std
float32 azimuth_std
uint32 extended_status
uint16 seconds_since_update
"""
SEPARATOR = "=" * 80 + "\n"
INSPVAX_FULL = INSPVAX + SEPARATOR + "MSG: novatel_msgs/CommonHeader\n" + COMMON_HEADER
NAVPVT = """uint32 iTOW
uint16 year
uint8 month
uint8 day
uint8 hour
uint8 min
uint8 sec
uint8 valid
uint32 tAcc
int32 nano
uint8 fixType
uint8 flags
uint8 FLAGS_GNSS_FIX_OK=1
uint8 flags2
uint8 numSV
int32 lon
int32 lat
int32 height
int32 hMSL
uint32 hAcc
uint32 vAcc
int32 velN
int32 velE
int32 velD
int32 gSpeed
int32 heading
uint32 sAcc
uint32 headAcc
uint16 pDOP
uint8[6] reserved1
int32 headVeh
int16 magDec
uint16 magAcc
"""

INT8, UINT8, INT16, UINT16, INT32, UINT32, FLOAT32, FLOAT64 = 1, 2, 3, 4, 5, 6, 7, 8
STRUCT_CODE = {INT8: 'b', UINT8: 'B', INT16: 'h', UINT16: 'H', INT32: 'i', UINT32: 'I', FLOAT32: 'f', FLOAT64: 'd'}


def read_pcd(path):
    """Reads a binary PCD as written by perception::WritePcdBinary: dict of per-field lists."""
    with open(path, 'rb') as f:
        data = f.read()
    header, pos = {}, 0
    while True:
        end = data.index(b'\n', pos)
        line = data[pos:end].decode()
        pos = end + 1
        if not line or line.startswith('#'):
            continue
        key, *values = line.split()
        header[key] = values
        if key == 'DATA':
            assert values == ['binary'], path
            break
    names, sizes, types = header['FIELDS'], [int(s) for s in header['SIZE']], header['TYPE']
    code = {('F', 4): 'f', ('F', 8): 'd', ('U', 1): 'B', ('U', 2): 'H', ('U', 4): 'I', ('I', 1): 'b', ('I', 2): 'h',
            ('I', 4): 'i'}
    fmt = '<' + ''.join(code[(t, s)] for t, s in zip(types, sizes))
    n = int(header['POINTS'][0])
    step = struct.calcsize(fmt)
    cols = {name: [] for name in names}
    for i in range(n):
        for name, v in zip(names, struct.unpack_from(fmt, data, pos + i * step)):
            cols[name].append(v)
    return cols


def stamp_of_gpst(tow_s):
    """genpy.Time (UTC) of a GPST time of week in WEEK."""
    unix = GPS_EPOCH_UNIX + WEEK * 604800 + tow_s - LEAP_S
    sec = math.floor(unix)
    nsec = int(round((unix - sec) * 1e9))
    if nsec >= 1000000000:
        sec, nsec = sec + 1, nsec - 1000000000
    return genpy.Time(int(sec), nsec)


def f32(v):
    return struct.unpack('<f', struct.pack('<f', v))[0]


def make_cloud(cols, order, fields, point_step, big_endian=False, height=1, width=None, row_pad=0):
    """A PointCloud2 of the points `order` (indices into cols, None for a NaN
    return), fields: (name, offset, datatype, column, scale)."""
    msg = PointCloud2()
    n = len(order)
    msg.height = height
    msg.width = width if width is not None else n // height
    assert msg.width * msg.height == n
    msg.point_step = point_step
    msg.row_step = msg.width * point_step + row_pad
    msg.is_bigendian = big_endian
    msg.is_dense = all(i is not None for i in order)
    msg.fields = [PointField(name=name, offset=off, datatype=dt, count=1) for name, off, dt, _, _ in fields]
    endian = '>' if big_endian else '<'
    buf = bytearray(msg.row_step * msg.height)
    for k, idx in enumerate(order):
        row, col = divmod(k, msg.width)
        base = row * msg.row_step + col * point_step
        for name, off, dt, column, scale in fields:
            if idx is None:
                v = float('nan') if dt in (FLOAT32, FLOAT64) else 0
            else:
                v = cols[column][idx] * scale
                if dt not in (FLOAT32, FLOAT64):
                    v = int(round(v))
            struct.pack_into(endian + STRUCT_CODE[dt], buf, base + off, v)
    msg.data = bytes(buf)
    return msg


def velodyne_fields():
    # velodyne_pointcloud PointXYZIRT: x y z, 4 bytes padding, intensity, ring, time.
    return [('x', 0, FLOAT32, 'x', 1), ('y', 4, FLOAT32, 'y', 1), ('z', 8, FLOAT32, 'z', 1),
            ('intensity', 16, FLOAT32, 'intensity', 1), ('ring', 20, UINT16, 'ring', 1),
            ('time', 24, FLOAT32, 'time', 1)]


def read_truth(path, rows):
    out = []
    with open(path) as f:
        for line in f:
            week, tow, lat, lon, h = line.strip().split(',')
            out.append((int(week), float(tow), float(lat), float(lon), float(h)))
            if len(out) == rows:
                break
    return out


def azimuths(track):
    """Direction of travel (deg clockwise from north) between consecutive truth rows."""
    out = []
    for i in range(len(track)):
        a, b = track[max(i - 1, 0)], track[min(i + 1, len(track) - 1)]
        dn = (b[2] - a[2]) * 111320.0
        de = (b[3] - a[3]) * 111320.0 * math.cos(math.radians(a[2]))
        out.append(math.degrees(math.atan2(de, dn)) % 360.0 if (dn or de) else 0.0)
    return out


def inspvax_class():
    return genpy.dynamic.generate_dynamic('novatel_msgs/INSPVAX', INSPVAX_FULL)['novatel_msgs/INSPVAX']


def write_truth_topics(bag, track, types):
    """INSPVAX (GPST from the NovAtel header), NavSatFix, NavPVT, Odometry, PoseStamped rows."""
    Inspvax = inspvax_class()
    NavPvt = genpy.dynamic.generate_dynamic('ublox_msgs/NavPVT', NAVPVT)['ublox_msgs/NavPVT']
    heads = azimuths(track)
    for i, (week, tow, lat, lon, h) in enumerate(track):
        stamp = stamp_of_gpst(tow)
        rec = stamp + genpy.Duration.from_sec(LATENCY_S)
        roll, pitch = 0.5 + 0.1 * i, -1.0 + 0.05 * i  # degrees
        if 'inspvax' in types:
            m = Inspvax()
            m.header.gps_week = week
            m.header.gps_week_seconds = int(round(tow * 1000))
            m.ins_status = 3
            m.latitude, m.longitude, m.altitude, m.undulation = lat, lon, h - UNDULATION_M, UNDULATION_M
            m.roll, m.pitch, m.azimuth = roll, pitch, heads[i]
            bag.write('/novatel_data/inspvax', m, rec)
        if 'fix' in types:
            m = NavSatFix()
            m.header.stamp = stamp
            m.header.frame_id = 'gps'
            m.status.status = NavSatStatus.STATUS_NO_FIX if i == 3 else NavSatStatus.STATUS_FIX
            m.latitude, m.longitude, m.altitude = lat, lon, h
            bag.write('/fix', m, rec)
        if 'navpvt' in types:
            m = NavPvt()
            m.iTOW = int(round(tow * 1000))
            m.flags = 0 if i == 5 else 1
            m.lat, m.lon, m.height = int(round(lat * 1e7)), int(round(lon * 1e7)), int(round(h * 1000))
            bag.write('/navpvt', m, rec)
        # Orientation of the vehicle (x forward, y left, z up) in ENU: yaw = 90 - heading,
        # R = Rz(yaw) Ry(-pitch) Rx(roll) as a quaternion.
        q = quaternion_zyx(math.radians(90.0 - heads[i]), math.radians(-pitch), math.radians(roll))
        if 'odom' in types:
            m = Odometry()
            m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, 'map', 'base_link'
            m.pose.pose.position.x = float(i)
            m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y, \
                m.pose.pose.orientation.z = q
            m.pose.covariance = [0.01 * k for k in range(36)]
            bag.write('/odom', m, rec)
        if 'pose' in types:
            m = PoseStamped()
            m.header.stamp, m.header.frame_id = stamp, 'map'
            m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z = q
            bag.write('/pose', m, rec)


def quaternion_zyx(yaw, pitch, roll):
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)


def end_stamp(middle_tow, cols, period_s):
    """header.stamp (UTC) at the end of the turn (velodyne_driver's default)."""
    if 'time' in cols:
        t = cols['time']
        return stamp_of_gpst(middle_tow + (max(t) - 0.5 * (min(t) + max(t))))
    return stamp_of_gpst(middle_tow + 0.5 * period_s)


def layouts(scans_dir, truth_csv, out_dir):
    nus = read_pcd(scans_dir + '/nuscenes.pcd')   # x y z intensity ring time
    kitti = read_pcd(scans_dir + '/kitti.pcd')    # x y z intensity
    av2 = read_pcd(scans_dir + '/av2.pcd')        # x y z intensity ring time
    bag = rosbag.Bag(out_dir + '/layouts.bag', 'w')
    n = len(nus['x'])
    clouds = []
    # 0: Velodyne XYZIRT, float32, padded.
    clouds.append((nus, make_cloud(nus, list(range(n)), velodyne_fields(), 32)))
    # 1: float64 x y z intensity (KITTI), no per-point time.
    f64 = [('x', 0, FLOAT64, 'x', 1), ('y', 8, FLOAT64, 'y', 1), ('z', 16, FLOAT64, 'z', 1),
           ('intensity', 24, FLOAT64, 'intensity', 1)]
    clouds.append((kitti, make_cloud(kitti, list(range(len(kitti['x']))), f64, 32)))
    # 2: big-endian Velodyne layout.
    clouds.append((nus, make_cloud(nus, list(range(n)), velodyne_fields(), 32, big_endian=True)))
    # 3: organized: one row per ring, columns in the scan's order, NaN returns
    # after the last point of each ring; row_step padded by 16 bytes.
    rows = {}
    for i, r in enumerate(nus['ring']):
        rows.setdefault(r, []).append(i)
    rings = sorted(rows)
    width = max(len(v) for v in rows.values()) + 3  # every row ends in NaN returns
    order = []
    for r in rings:
        order += rows[r] + [None] * (width - len(rows[r]))
    clouds.append((nus, make_cloud(nus, order, velodyne_fields(), 32, height=len(rings), width=width, row_pad=16)))
    for k, (cols, msg) in enumerate(clouds):
        msg.header.frame_id = 'velodyne'
        msg.header.seq = k
        msg.header.stamp = end_stamp(SCAN_MIDDLE_TOW0 + k, cols, 0.1)
        bag.write('/velodyne_points', msg, msg.header.stamp + genpy.Duration.from_sec(LATENCY_S))
    # Ouster-like: t (uint32 ns from the stamp = start of the turn), ring uint8,
    # intensity uint16, point_step 48 with padding.
    ouster = [('x', 0, FLOAT32, 'x', 1), ('y', 4, FLOAT32, 'y', 1), ('z', 8, FLOAT32, 'z', 1),
              ('t', 20, UINT32, 'time', 1e9), ('intensity', 24, UINT16, 'intensity', 1),
              ('ring', 26, UINT8, 'ring', 1)]
    msg = make_cloud(av2, list(range(len(av2['x']))), ouster, 48)
    t_ns = [int(round(v * 1e9)) for v in av2['time']]
    msg.header.frame_id = 'os_sensor'
    msg.header.stamp = stamp_of_gpst(OUSTER_MIDDLE_TOW - 0.5 * (min(t_ns) + max(t_ns)) * 1e-9)
    bag.write('/os_cloud_node/points', msg, msg.header.stamp + genpy.Duration.from_sec(0.11))
    write_truth_topics(bag, read_truth(truth_csv, TRUTH_ROWS), {'inspvax', 'fix', 'navpvt', 'odom', 'pose'})
    bag.close()


def errors(scans_dir, out_dir):
    kitti = read_pcd(scans_dir + '/kitti.pcd')
    bag = rosbag.Bag(out_dir + '/errors.bag', 'w')
    t = stamp_of_gpst(46701.0)
    # An unknown type, with its definition.
    fix_def = 'float64 lat\nfloat64 lon\n'
    custom = genpy.dynamic.generate_dynamic('my_msgs/Fix', fix_def)['my_msgs/Fix']
    bag.write('/custom_truth', custom(lat=22.3, lon=114.2), t)
    # A known type whose definition lacks `latitude` (an older or edited driver).
    # (raw records with the connection header given as it is)
    class RawType:
        _md5sum = '0' * 32
    no_lat = INSPVAX_FULL.replace('float64 latitude\n', '')
    data = b'\x00' * 200
    bag.write('/inspvax_no_latitude', ('novatel_msgs/INSPVAX', data, '0' * 32, RawType), t, raw=True,
              connection_header={'topic': '/inspvax_no_latitude', 'type': 'novatel_msgs/INSPVAX', 'md5sum': '0' * 32,
                                 'message_definition': no_lat})
    # A definition that uses novatel_msgs/CommonHeader without defining it.
    bag.write('/inspvax_undefined_header', ('novatel_msgs/INSPVAX', data, '0' * 32, RawType), t, raw=True,
              connection_header={'topic': '/inspvax_undefined_header', 'type': 'novatel_msgs/INSPVAX',
                                 'md5sum': '0' * 32, 'message_definition': INSPVAX})
    # A NavSatFix cut short: the second message ends inside `altitude`.
    good = NavSatFix()
    good.header.stamp = t
    good.latitude, good.longitude, good.altitude = 22.3, 114.2, 5.0
    buf = io.BytesIO()
    good.serialize(buf)
    full = buf.getvalue()
    bag.write('/short_fix', good, t)
    bag.write('/short_fix', ('sensor_msgs/NavSatFix', full[:len(full) - 80], NavSatFix._md5sum, NavSatFix), t, raw=True)
    # A PointCloud2 whose data is shorter than width * height * point_step.
    f32_fields = [('x', 0, FLOAT32, 'x', 1), ('y', 4, FLOAT32, 'y', 1), ('z', 8, FLOAT32, 'z', 1)]
    for k in range(3):
        msg = make_cloud(kitti, list(range(len(kitti['x']))), f32_fields, 16)
        if k == 2:
            msg.data = msg.data[:len(msg.data) - 16 * 10]
        msg.header.stamp = t + genpy.Duration.from_sec(0.1 * k)
        bag.write('/short_cloud', msg, msg.header.stamp)
    bag.close()


def demo(scans_dir, truth_csv, obs_file, out_dir):
    """The real AV2 and KITTI scans moved onto epochs of the real UrbanNav drive."""
    av2 = read_pcd(scans_dir + '/av2.pcd')
    kitti = read_pcd(scans_dir + '/kitti.pcd')
    epochs = []
    with open(obs_file) as f:
        for line in f:
            if line.startswith('> '):
                y, mo, d, h, mi, s = line[2:29].split()
                sod = int(h) * 3600 + int(mi) * 60 + float(s)
                # 2019-04-28 is a Sunday: GPS time of week = seconds of day.
                assert (int(y), int(mo), int(d)) == (2019, 4, 28), line
                epochs.append(sod)
    wanted = [46710.0, 46730.0, 46750.0]
    chosen = [min(epochs, key=lambda e: abs(e - w)) for w in wanted]
    bag = rosbag.Bag(out_dir + '/demo.bag', 'w')
    fields = [('x', 0, FLOAT32, 'x', 1), ('y', 4, FLOAT32, 'y', 1), ('z', 8, FLOAT32, 'z', 1),
              ('intensity', 16, FLOAT32, 'intensity', 1)]
    for k, (tow, cols) in enumerate(zip(chosen, [av2, kitti, av2])):
        msg = make_cloud(cols, list(range(len(cols['x']))), fields, 32)
        msg.header.frame_id = 'velodyne'
        msg.header.stamp = stamp_of_gpst(tow + 0.05)  # end of a 10 Hz turn whose middle is the epoch
        bag.write('/velodyne_points', msg, msg.header.stamp + genpy.Duration.from_sec(LATENCY_S))
    track = [r for r in read_truth(truth_csv, 200) if 46701.0 <= r[1] <= 46760.0]
    write_truth_topics(bag, track, {'inspvax'})
    bag.close()
    print(' '.join('%.7f' % t for t in chosen))


def main(argv):
    if len(argv) >= 5 and argv[1] == 'layouts':
        layouts(argv[2], argv[3], argv[4])
    elif len(argv) >= 4 and argv[1] == 'errors':
        errors(argv[2], argv[3])
    elif len(argv) >= 6 and argv[1] == 'demo':
        demo(argv[2], argv[3], argv[4], argv[5])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
