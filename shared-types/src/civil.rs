//! Civil dates (proleptic Gregorian calendar, UTC) and days since 1970-01-01, the
//! one place the tree does calendar arithmetic (NMEA dates to seconds, report
//! time stamps).
//!
//! Howard Hinnant's `days_from_civil` and `civil_from_days` ("chrono-Compatible
//! Low-Level Date Algorithms"): the year is shifted to start on 1 March, so that the
//! leap day is the last day of the shifted year, and split into 400-year eras of
//! 146 097 days; exact for every `i64` year whose day count fits in `i64`.

/// Whether `year` is a Gregorian leap year (every 4th, except centuries not
/// divisible by 400).
#[must_use]
pub fn is_leap_year(year: i64) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Days in `month` (1..=12) of `year`, `None` for another month number.
#[must_use]
pub fn days_in_month(year: i64, month: u32) -> Option<u32> {
    match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => Some(31),
        4 | 6 | 9 | 11 => Some(30),
        2 if is_leap_year(year) => Some(29),
        2 => Some(28),
        _ => None,
    }
}

/// Days from 1970-01-01 to `year`-`month`-`day` (negative before it). `month` 1..=12
/// and `day` 1..=31 are not checked against each other (see [`days_in_month`]).
#[must_use]
pub fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let (m, d) = (i64::from(month), i64::from(day));
    let y = year - i64::from(m <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if m > 2 { -3 } else { 9 }) + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The civil date `(year, month, day)` of `days` after 1970-01-01 (the inverse of
/// [`days_from_civil`]).
#[must_use]
pub fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    // 1 ≤ d ≤ 31 and 1 ≤ m ≤ 12 by construction.
    (y, m as u32, d as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Python's `date(y, m, d).toordinal() − date(1970, 1, 1).toordinal()` (its
    /// own proleptic Gregorian ordinal, an independent implementation).
    const TABLE: [((i64, u32, u32), i64); 12] = [
        ((1970, 1, 1), 0),
        ((1969, 12, 31), -1),
        ((2000, 2, 29), 11_016),
        ((2000, 3, 1), 11_017),
        ((1900, 3, 1), -25_508),
        ((2100, 2, 28), 47_540),
        ((2100, 3, 1), 47_541),
        ((1600, 1, 1), -135_140),
        ((2026, 12, 25), 20_812),
        ((2038, 1, 19), 24_855),
        ((9999, 12, 31), 2_932_896),
        ((1, 1, 1), -719_162),
    ];

    #[test]
    fn days_match_an_independent_calendar() {
        for ((y, m, d), days) in TABLE {
            assert_eq!(days_from_civil(y, m, d), days, "{y}-{m}-{d}");
            assert_eq!(civil_from_days(days), (y, m, d), "day {days}");
        }
    }

    #[test]
    fn days_and_dates_are_inverse_and_consecutive() {
        // Every day from 1599-12-31 to 2401-01-01 (two full 400-year eras and their
        // edges): the next day is the next date, by the month lengths.
        let (mut y, mut m, mut d) = civil_from_days(days_from_civil(1599, 12, 31));
        assert_eq!((y, m, d), (1599, 12, 31));
        for days in days_from_civil(1599, 12, 31)..days_from_civil(2401, 1, 1) {
            assert_eq!(days_from_civil(y, m, d), days);
            assert_eq!(civil_from_days(days), (y, m, d));
            d += 1;
            if Some(d) > days_in_month(y, m) {
                (m, d) = (m + 1, 1);
                if m > 12 {
                    (y, m) = (y + 1, 1);
                }
            }
        }
        assert_eq!((y, m, d), (2401, 1, 1));
    }

    #[test]
    fn leap_years() {
        assert!(is_leap_year(2000) && is_leap_year(2024) && is_leap_year(1600));
        assert!(!is_leap_year(1900) && !is_leap_year(2100) && !is_leap_year(2023));
        assert_eq!(days_in_month(2024, 2), Some(29));
        assert_eq!(days_in_month(2023, 2), Some(28));
        assert_eq!(days_in_month(2023, 13), None);
    }
}
