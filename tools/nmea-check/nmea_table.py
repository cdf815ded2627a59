#!/usr/bin/env python3
"""Per-log table of issue 16's "Done when": epochs that pynmea2 reads as a valid
position fix (GGA/GNS/RMC/GLL) against the gnss.csv rows `sinsctl import-nmea` writes.

    target/pyvenv/bin/python tools/nmea-check/nmea_table.py \
        --sinsctl target/debug/sinsctl GPSD/test/daemon/*.log   # GPSD: a gpsd checkout

An epoch is one UTC time of day (rounded to 1 ms) in a log; it is pynmea2-valid when
one of its GGA/GNS/RMC/GLL sentences parses in pynmea2 (checksum checked) with a
latitude and longitude and pynmea2 calls it valid: GGA quality 1..5, RMC/GLL status A
(RMC: mode in ADEFMPRS when present), GNS a mode letter other than N. A gnss.csv row
is matched to the epoch of its time of day. For each log the table gives the valid
epochs, the rows, the valid epochs that got a row (%), rows whose epoch is not valid,
and the largest position (m) and velocity (m/s) difference to pynmea2 (velocity from
the epoch's RMC, else VTG, where both have speed and course).
"""
import argparse, csv, math, os, subprocess, sys, tempfile

import pynmea2

R_EARTH = 6378137.0
KN = 1852.0 / 3600.0


def sod(ts):
    return round(ts.hour * 3600 + ts.minute * 60 + ts.second + ts.microsecond * 1e-6, 3)


def lines_of(path):
    with open(path, 'rb') as f:
        data = f.read()
    if data.startswith(b'\xef\xbb\xbf'):
        data = data[3:]
    for raw in data.splitlines():
        s = raw.decode('ascii', 'replace')
        i = s.rfind('$')
        if i >= 0:
            yield s[i:].strip()


def pynmea2_epochs(path):
    """{sod: {'pos': (lat, lon) or None, 'vel': (ve, vn) or None}} of valid epochs."""
    epochs, last_t = {}, None
    for s in lines_of(path):
        try:
            m = pynmea2.parse(s, check=True)
        except Exception:
            continue
        try:
            t = m.timestamp
        except Exception:
            t = None
        kind = getattr(type(m), '__name__', '')
        if kind == 'VTG':
            if last_t is not None and last_t in epochs and epochs[last_t]['vel'] is None:
                try:
                    sp, co = float(m.spd_over_grnd_kts), float(m.true_track)
                    epochs[last_t]['vel'] = (sp * KN * math.sin(math.radians(co)), sp * KN * math.cos(math.radians(co)))
                except (TypeError, ValueError):
                    pass
            continue
        if kind not in ('GGA', 'GNS', 'RMC', 'GLL') or t is None or not hasattr(t, 'hour'):
            continue
        t_now = sod(t)
        # A time seen before, after other times in between (a receiver repeating
        # an old UTC, humminbird-M37): the epoch is its first run of sentences.
        if t_now in epochs and t_now != last_t:
            last_t = None
            continue
        last_t = t_now
        if kind == 'GNS':
            mode = (m.mode_indicator or '')
            valid = any(c != 'N' for c in mode) and mode != ''
        else:
            try:
                valid = bool(m.is_valid)
            except Exception:
                valid = False
        if not valid or not m.lat or not m.lon:
            continue
        try:
            lat, lon = m.latitude, m.longitude
        except Exception:
            continue
        e = epochs.setdefault(last_t, {'pos': None, 'vel': None})
        # The position of an epoch: GGA/GNS first (as sinsd), else RMC/GLL.
        if e['pos'] is None or (kind in ('GGA', 'GNS') and not e.get('gga')):
            e['pos'] = (lat, lon)
            e['gga'] = kind in ('GGA', 'GNS')
        if kind == 'RMC' and e['vel'] is None:
            try:
                sp, co = float(m.spd_over_grnd), float(m.true_course)
                e['vel'] = (sp * KN * math.sin(math.radians(co)), sp * KN * math.cos(math.radians(co)))
            except (TypeError, ValueError):
                pass
    return epochs


def import_rows(sinsctl, path):
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([sinsctl, 'import-nmea', path, '--out', d, '--time', 'utc', '--log', 'error'],
                           capture_output=True, text=True)
        rows = []
        g = os.path.join(d, 'gnss.csv')
        if os.path.exists(g):
            with open(g) as f:
                for row in csv.DictReader(f):
                    rows.append(row)
        return rows, r.returncode


def expected_rows(directory, path):
    """The `G,` rows of a regression expected-output file (daemons/core/nmea/tests)."""
    keys = ['t_s', 'lat_deg', 'lon_deg', 'h_m', 've_mps', 'vn_mps', 'sigma_vel_mps', 'quality']
    rows = []
    with open(os.path.join(directory, os.path.basename(path) + '.out')) as f:
        for line in f:
            if line.startswith('G,'):
                rows.append(dict(zip(keys, line.strip().split(',')[1:])))
    return rows, 0


def num(v):
    return float(v) if v not in (None, '') else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--sinsctl', default='target/debug/sinsctl')
    ap.add_argument('--expected', help='check the regression expected-output files in this directory '
                    'instead of running sinsctl')
    ap.add_argument('logs', nargs='+')
    a = ap.parse_args()
    tot_valid = tot_hit = tot_rows = tot_bad = 0
    print(f"| log | pynmea2 valid epochs | gnss.csv rows | valid epochs with a row | % | rows of no valid epoch | max Δpos m | max Δv m/s |")
    print("|---|---|---|---|---|---|---|---|")
    below = []
    for path in a.logs:
        ep = pynmea2_epochs(path)
        rows, rc = expected_rows(a.expected, path) if a.expected else import_rows(a.sinsctl, path)
        hit, bad, dpos, dvel = 0, 0, 0.0, 0.0
        seen = set()
        for row in rows:
            t = round(float(row['t_s']) % 86400.0, 3)
            e = ep.get(t)
            if e is None:
                bad += 1
                continue
            if t not in seen:
                hit += 1
                seen.add(t)
            lat, lon = float(row['lat_deg']), float(row['lon_deg'])
            dn = math.radians(lat - e['pos'][0]) * R_EARTH
            de = math.radians(lon - e['pos'][1]) * R_EARTH * math.cos(math.radians(lat))
            dpos = max(dpos, math.hypot(de, dn))
            ve, vn = num(row.get('ve_mps')), num(row.get('vn_mps'))
            if e['vel'] is not None and ve is not None and vn is not None:
                dvel = max(dvel, math.hypot(ve - e['vel'][0], vn - e['vel'][1]))
        n = len(ep)
        pct = 100.0 * hit / n if n else float('nan')
        tot_valid += n; tot_hit += hit; tot_rows += len(rows); tot_bad += bad
        name = os.path.basename(path)
        if n and pct < 95.0:
            below.append(name)
        print(f"| {name} | {n} | {len(rows)} | {hit} | {pct:.1f} | {bad} | {dpos:.3f} | {dvel:.3f} |")
    pct = 100.0 * tot_hit / tot_valid if tot_valid else float('nan')
    print(f"| **total** ({len(a.logs)} logs) | {tot_valid} | {tot_rows} | {tot_hit} | {pct:.1f} | {tot_bad} | | |")
    print(f"\nlogs below 95 %: {', '.join(below) if below else 'none'}")


if __name__ == '__main__':
    main()
