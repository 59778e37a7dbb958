// RINEX navigation reader: versions 2.x (GPS .n, GLONASS .g, mixed) and 3.x
// / 4.00 (mixed; GPS LNAV, QZSS, Galileo I/NAV and F/NAV, BeiDou D1/D2,
// GLONASS), plain or gzip. Several files merge into one NavData.
#pragma once

#include <string>
#include <vector>

#include "core/ephemeris.h"
#include "core/status.h"

namespace skygraph {

// Counters of one or several reads: ReadRinexNav adds to them (it does not
// reset them), so one RinexNavStats can follow several files.
struct RinexNavStats {
  int records = 0;              // ephemerides stored (before NavData's duplicate removal)
  int records_skipped = 0;      // malformed records skipped
  int unsupported_records = 0;  // SBAS, IRNSS, RINEX 4 CNAV/CNV1-3/STO/EOP and ION other than GPS LNAV, BDS D1D2
  int ion_records = 0;          // RINEX 4 ION records read (GPS LNAV, BeiDou D1/D2 Klobuchar)
  // ReadRinexNavFiles: steps of the GPS ionosphere fallback that found
  // nothing before the one used (0: the first file's header, 1: another
  // file's header, 2: a RINEX 4 ION record, 3: RTKLIB's default).
  int iono_fallback_steps = 0;
  std::vector<std::string> messages;  // first kMaxMessages problems, "file:line: expected ..."
  static constexpr size_t kMaxMessages = 50;
};

// Reads one file and adds its content to *nav (then calls nav->Finalize()).
// A missing file or a bad header (not a navigation file, unknown version, no
// END OF HEADER) is an error "path:line: ..." and adds nothing. A bad record
// (non-numeric or blank required field, too few lines, bad satellite id or
// epoch) is skipped and counted in *stats; reading resumes at the next record
// start line. Header IONOSPHERIC CORR GPSA/GPSB (RINEX 2: ION ALPHA/BETA) and
// BDSA/BDSB set nav->gps_iono / bds_iono (source kHeader); a file without
// them gives its earliest RINEX 4 ION record (GPS LNAV, BeiDou D1D2; source
// kRinex4IonRecord). Coefficients already in *nav from a better source
// (IonoSource order) are kept. LEAP SECONDS sets nav->leap_seconds
// (GPST - UTC; a BDS value is converted); absent ones leave *nav unchanged.
// Times are converted to GPST as ephemeris.h says: GPS/QZSS/Galileo toc read
// on the GPST scale, BeiDou toc BDT + 14 s, GLONASS epoch UTC + leap seconds;
// toe and ttr from the message's week and seconds of week, moved by whole
// weeks to lie nearest to toc (resp. toe). GLONASS tau_n_s is minus the
// file's "-TauN" field; km, km/s, km/s^2 become m, m/s, m/s^2. Galileo
// data_source keeps the whole RINEX field (bits 0-2 kGal*, bits 8-9).
Status ReadRinexNav(const std::string& path, NavData* nav, RinexNavStats* stats = nullptr);
// Reads and merges several files; stops at the first file that cannot be read.
// GPS Klobuchar coefficients, in this order: the first file's header
// (IonoSource::kHeader), another file's header (kOtherNavFile), a RINEX 4 ION
// record (kRinex4IonRecord), RTKLIB's default (kDefaultKlobuchar); every
// step past the first is a message in stats naming the files.
Result<NavData> ReadRinexNavFiles(const std::vector<std::string>& paths, RinexNavStats* stats = nullptr);

}  // namespace skygraph
