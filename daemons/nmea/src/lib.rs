//! Strict NMEA 0183 / IEC 61162-1 sentences in and out (issue 5).
