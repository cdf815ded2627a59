//! The byte-stream decoder against what links deliver: garbage bytes, partial
//! lines, every line-end variant, over-long lines, wrong checksums, sentences
//! split across UDP datagrams, IEC 61162-450 datagrams with tag blocks. Each
//! malformed piece is counted by kind and never becomes a sentence.

use crate::common::line;
use nmea0183::iec450::DatagramWriter;
use nmea0183::{Decoded, Decoder, Error, ErrorKind, Sentence};

fn run(chunks: &[&[u8]], datagrams: bool) -> (Vec<Decoded>, Vec<Error>, Decoder) {
    let mut d = Decoder::new();
    let (mut ok, mut bad) = (Vec::new(), Vec::new());
    for c in chunks {
        let mut on = |r: Result<Decoded, Error>| match r {
            Ok(s) => ok.push(s),
            Err(e) => bad.push(e),
        };
        if datagrams { d.datagram(c, &mut on) } else { d.feed(c, &mut on) }
    }
    d.finish(|r| match r {
        Ok(s) => ok.push(s),
        Err(e) => bad.push(e),
    });
    (ok, bad, d)
}

fn hdt(h: f64) -> String {
    line(&format!("GPHDT,{h:.2},T"))
}

fn headings(ok: &[Decoded]) -> Vec<f64> {
    ok.iter()
        .map(|d| match &d.sentence {
            Sentence::Hdt(h) => h.heading_deg.unwrap_or(f64::NAN),
            other => panic!("unexpected {other:?}"),
        })
        .collect()
}

#[test]
fn every_line_end_variant() {
    let text = format!("{}\r\n{}\n{}\r{}\n\r{}", hdt(1.0), hdt(2.0), hdt(3.0), hdt(4.0), hdt(5.0));
    let (ok, bad, d) = run(&[text.as_bytes()], false);
    assert_eq!(headings(&ok), vec![1.0, 2.0, 3.0, 4.0, 5.0], "the last line needs no line end");
    assert!(bad.is_empty(), "{bad:?}");
    assert_eq!(d.counters().sentences, 5);
}

#[test]
fn garbage_partial_lines_and_bad_checksums_are_counted_not_used() {
    let good = hdt(10.0);
    let mut wrong = hdt(11.0);
    wrong.replace_range(wrong.len() - 2.., "00");
    let stream = format!(
        "{tail}\r\n@@noise{good}\r\n{wrong}\r\n{half}{good}\r\nno dollar here\r\n$GPHDT,12.00,T\r\n",
        tail = &good[5..], // a partial line: we joined mid-sentence
        half = &good[..9], // a sentence that lost its line end
    );
    // Non-ASCII noise bytes where the marker is.
    let at = stream.find("@@").expect("marker");
    let mut bytes = stream.as_bytes().to_vec();
    bytes.splice(at..at + 2, [0x00, 0x7f, 0xff]);
    let (ok, bad, d) = run(&[&bytes], false);
    assert_eq!(headings(&ok), vec![10.0, 10.0]);
    let c = d.counters();
    // tail: no `$` → NoStart; noise+good → Garbage then good; wrong → mismatch; half+good
    // → Garbage then good; "no dollar" → NoStart; no checksum → NoChecksum.
    assert_eq!(c.of(ErrorKind::NoStart), 2, "{bad:?}");
    assert_eq!(c.of(ErrorKind::Garbage), 2, "{bad:?}");
    assert_eq!(c.of(ErrorKind::ChecksumMismatch), 1);
    assert_eq!(c.of(ErrorKind::NoChecksum), 1);
    assert_eq!(c.malformed(), 6);
    assert_eq!(c.sentences, 2);
}

#[test]
fn byte_by_byte_is_the_same_as_all_at_once() {
    let text = format!("{}\r\n{}\r\n{}\r\n", hdt(1.0), line("GPXYZ,1"), hdt(2.0));
    let bytes: Vec<&[u8]> = text.as_bytes().chunks(1).collect();
    let (ok, bad, _) = run(&bytes, false);
    assert_eq!(headings(&ok), vec![1.0, 2.0]);
    assert_eq!(bad, vec![Error::Unsupported("XYZ".into())]);
}

#[test]
fn overlong_line_is_dropped_and_the_stream_resumes() {
    let flood = vec![b'A'; 10_000];
    let next = format!("\r\n{}\r\n", hdt(7.0));
    let (ok, bad, d) = run(&[&flood[..4000], &flood[4000..], next.as_bytes()], false);
    assert_eq!(headings(&ok), vec![7.0]);
    assert_eq!(bad, vec![Error::TooLong { len: 10_000, max: 256 }]);
    assert_eq!(d.counters().of(ErrorKind::TooLong), 1);
    // A line of 81 characters with a valid checksum (MTK DGPS GGA are 81): read,
    // counted as long; one over the limit of 240 is refused.
    let long = line(&format!("GPHDT,1.{},T", "0".repeat(67)));
    assert_eq!(long.len(), 81);
    let (ok, bad, d) = run(&[format!("{long}\r\n").as_bytes()], false);
    assert_eq!((ok.len(), bad.len(), d.counters().long_sentences), (1, 0, 1));
    let long = line(&format!("GPHDT,1.{},T", "0".repeat(227)));
    let (ok, bad, _) = run(&[format!("{long}\r\n").as_bytes()], false);
    assert!(ok.is_empty());
    assert_eq!(bad, vec![Error::TooLong { len: 241, max: 240 }]);
}

#[test]
fn sentence_split_across_plain_udp_datagrams() {
    let s = format!("{}\r\n{}\r\n", hdt(3.5), hdt(4.5));
    let b = s.as_bytes();
    // Split inside the first sentence, inside the CR LF, and inside the second.
    let (ok, bad, _) = run(&[&b[..7], &b[7..19], &b[19..20], &b[20..30], &b[30..]], true);
    assert_eq!(headings(&ok), vec![3.5, 4.5]);
    assert!(bad.is_empty(), "{bad:?}");
}

#[test]
fn iec_61162_450_datagrams_with_tag_blocks() -> Result<(), Error> {
    let mut w = DatagramWriter::new("IN0001");
    let (a, b) = (hdt(100.0), hdt(101.0));
    let d1 = w.datagram(&[&format!("{a}\r\n"), &format!("{b}\r\n")], Some(1_766_000_000))?;
    assert!(d1.starts_with(b"UdPbC\0\\s:IN0001,n:1,c:1766000000*"));
    // The last line of a 450 datagram needs no CR LF; a datagram is self-contained.
    let mut d2 = w.datagram(&[&hdt(102.0)], None)?;
    d2.truncate(d2.len()); // hdt() has no CR LF already
    let (ok, bad, _) = run(&[&d1, &d2], true);
    assert_eq!(headings(&ok), vec![100.0, 101.0, 102.0]);
    assert!(bad.is_empty(), "{bad:?}");
    let tags: Vec<_> = ok.iter().map(|d| d.tags.clone().expect("tag block")).collect();
    assert_eq!(tags.iter().map(|t| t.line_count).collect::<Vec<_>>(), vec![Some(1), Some(2), Some(3)]);
    assert!(tags.iter().all(|t| t.source.as_deref() == Some("IN0001")));
    assert_eq!(tags[0].unix_time, Some(1_766_000_000));
    // A corrupted tag block checksum rejects the sentence behind it.
    let mut bad_tag = d1.clone();
    let star = bad_tag.iter().position(|&c| c == b'*').expect("star");
    bad_tag[star + 1] = if bad_tag[star + 1] == b'0' { b'1' } else { b'0' };
    let (ok, bad, _) = run(&[&bad_tag], true);
    assert_eq!(headings(&ok), vec![101.0]);
    assert_eq!(bad.iter().map(Error::kind).collect::<Vec<_>>(), vec![ErrorKind::TagBlock]);
    Ok(())
}

#[test]
fn line_counter_wraps_at_999() -> Result<(), Error> {
    let mut w = DatagramWriter::new("IN0001");
    let s = format!("{}\r\n", hdt(1.0));
    let mut last = None;
    for _ in 0..1000 {
        let d = w.datagram(&[&s], None)?;
        let (ok, _, _) = run(&[&d], true);
        last = ok[0].tags.as_ref().and_then(|t| t.line_count);
    }
    assert_eq!(last, Some(1), "1000th line wraps to 1");
    Ok(())
}
