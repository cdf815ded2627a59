//! Checks across all messages.

use super::layout::FieldLayout;
use super::*;

/// `(name, LAYOUT, LAYOUT_HASH, FIELDS, type codes, size)` of every message.
type Row = (
    &'static str,
    &'static str,
    u64,
    &'static [FieldLayout],
    Vec<(&'static str, &'static str, String)>,
    usize,
);

fn all() -> Vec<Row> {
    macro_rules! row {
        ($t:ident) => {
            (
                stringify!($t),
                $t::LAYOUT,
                $t::LAYOUT_HASH,
                $t::FIELDS,
                $t::type_codes(),
                core::mem::size_of::<$t>(),
            )
        };
    }
    vec![
        row!(Header),
        row!(ImuSample),
        row!(GnssFix),
        row!(LogSpeed),
        row!(NavState),
        row!(FilterEpoch),
        row!(Correction),
        row!(Estimates),
        row!(ManeuverState),
        row!(Health),
        row!(AlignmentState),
        row!(Covariance),
        row!(Advice),
    ]
}

#[test]
fn hand_written_type_codes_match_the_real_types() {
    for (name, _, _, _, codes, _) in all() {
        for (field, written, actual) in codes {
            assert_eq!(written, actual, "{name}.{field}");
        }
    }
}

#[test]
fn layout_strings_list_every_field_at_its_offset() {
    // Rebuild the description from FIELDS and compare: the string that is hashed
    // names each field with its offset, in memory order, and ends with the size.
    for (name, layout, _, fields, _, size) in all() {
        let mut s = format!("{name}{{");
        for f in fields {
            s += &format!("{}:{}@{};", f.name, f.code, f.offset);
        }
        s += &format!("}}{size}");
        assert_eq!(layout, s, "{name}");
        let covered: usize = fields.iter().map(|f| f.size).sum();
        assert_eq!(covered, size, "{name}: fields must cover the struct (no padding)");
    }
}

#[test]
fn messages_start_with_the_header() {
    for (name, _, _, fields, _, _) in all().into_iter().skip(1) {
        assert_eq!((fields[0].name, fields[0].code, fields[0].offset), ("header", "Header", 0), "{name}");
    }
}

#[test]
fn layout_hashes_are_distinct_and_pinned() {
    // Distinct: no two messages can be confused by hash.
    let rows = all();
    for (i, a) in rows.iter().enumerate() {
        for b in &rows[i + 1..] {
            assert_ne!(a.2, b.2, "{} vs {}", a.0, b.0);
        }
    }
    // Pinned: the header's hash recomputed here with an independent, plain FNV-1a
    // loop over the hand-written description (expected string in header.rs tests).
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in Header::LAYOUT.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    assert_eq!(Header::LAYOUT_HASH, h);
    // A message's hash chains the header's layout before its own.
    let mut m = h;
    for b in ImuSample::LAYOUT.bytes() {
        m = (m ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    assert_eq!(ImuSample::LAYOUT_HASH, m);
}

#[test]
fn every_enum_round_trips_and_rejects_unknown_values() {
    for &q in FixQuality::ALL {
        assert_eq!(FixQuality::try_from(q.as_raw()), Ok(q));
    }
    for &m in NavMode::ALL {
        assert_eq!(NavMode::try_from(m.as_raw()), Ok(m));
    }
    for &m in AidingMode::ALL {
        assert_eq!(AidingMode::try_from(m.as_raw()), Ok(m));
    }
    for &p in AlignmentPhase::ALL {
        assert_eq!(AlignmentPhase::try_from(p.as_raw()), Ok(p));
    }
    let a = AlignmentState { phase: 3, ..AlignmentState::default() };
    assert_eq!(
        a.phase().expect_err("3 is not a phase").to_string(),
        "invalid value 3 in field `phase` of AlignmentState"
    );
    // Discriminants are 0..len, so len is the first unknown value.
    assert_eq!(FixQuality::try_from(FixQuality::ALL.len() as u8), Err(6));
    let g = GnssFix { fix_quality: 200, ..GnssFix::default() };
    let e = g.fix_quality().expect_err("200 is not a FixQuality");
    assert_eq!(e.to_string(), "invalid value 200 in field `fix_quality` of GnssFix");
    let mut m = ManeuverState { event: 3, ..ManeuverState::default() };
    assert!(m.event().is_err());
    m.set_event(TurnEventKind::Ended);
    assert_eq!(m.event(), Ok(TurnEventKind::Ended));
    m.set_sense(TurnSense::Port);
    assert_eq!(m.sense(), Ok(TurnSense::Port));
    let mut n = NavState { aiding: 7, ..NavState::default() };
    assert!(n.aiding().is_err());
    n.set_aiding(AidingMode::Observation);
    assert_eq!(n.aiding(), Ok(AidingMode::Observation));
}

#[test]
fn a_nested_message_changes_the_hash_of_its_container() {
    // FilterEpoch nests GnssFix and LogSpeed: its hash chains Header, GnssFix and
    // LogSpeed layouts before its own (plain FNV-1a loop, independent of the macro).
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in [Header::LAYOUT, GnssFix::LAYOUT, LogSpeed::LAYOUT, FilterEpoch::LAYOUT].concat().bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    assert_eq!(FilterEpoch::LAYOUT_HASH, h);
    let e = FilterEpoch::default();
    assert!(e.gnss().is_none() && e.log().is_none());
}

#[test]
fn defaults_mean_unknown() {
    assert!(!ImuSample::default().is_usable());
    assert!(!GnssFix::default().has_position());
    assert_eq!(GnssFix::default().fix_quality(), Ok(FixQuality::None));
    assert!(LogSpeed::default().v_long.is_nan());
    assert!(NavState::default().attitude_b_n().is_none());
    assert!(Correction::default().is_finite(), "the default correction is zero, not NaN");
    let e = Estimates::default();
    assert!(e.x.iter().chain(&e.sigma).all(|v| v.is_nan()));
    let m = ManeuverState::default();
    assert!(!m.in_turn() && m.turn_start_ns == TIME_NONE_NS && m.event() == Ok(TurnEventKind::None));
    let a = AlignmentState::default();
    assert!(a.phase() == Ok(AlignmentPhase::Coarse) && a.sigma_heading.is_nan() && a.heading.is_nan());
}

#[test]
fn usability_checks() {
    let h = Header::new(1, 2, 3, 0, 0);
    let mut s = ImuSample::new(h, [1e-5; 3], [1e-3; 3], 10_000_000);
    assert!(s.is_usable());
    s.header.set(ImuSample::GYRO_FAULT, true);
    assert!(!s.is_usable());
    let mut c = Correction::zero(h, 42);
    c.dv_n[1] = f64::NAN;
    assert!(!c.is_finite());
    let mut g = GnssFix { lat: 0.5, lon: 0.1, h: 3.0, ..GnssFix::default() };
    assert!(!g.has_position(), "quality None");
    g.set_fix_quality(FixQuality::RtkFixed);
    assert!(g.has_position());
    g.set_fix_quality(FixQuality::DeadReckoning);
    assert!(!g.has_position(), "receiver dead reckoning is not a satellite fix");
}
