//! Re-encode an RGB PNG as an 8-bit palette PNG: the figures are line plots with
//! few colours (plus anti-aliasing shades), so the 256 most frequent colours
//! carry the picture, and one byte per pixel with maximum deflate makes the
//! committed files about a third of the size.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Errors of [`to_palette`], naming the file.
#[derive(Debug, thiserror::Error)]
pub enum PaletteError {
    /// Reading or writing the file.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
}

/// The palette: the most frequent colours (at most 256), and for every colour of
/// the image the index of the nearest palette entry (squared RGB distance).
fn build_palette(rgb: &[u8]) -> (Vec<[u8; 3]>, HashMap<[u8; 3], u8>) {
    let mut counts: HashMap<[u8; 3], u64> = HashMap::new();
    for p in rgb.chunks_exact(3) {
        *counts.entry([p[0], p[1], p[2]]).or_insert(0) += 1;
    }
    let mut by_freq: Vec<([u8; 3], u64)> = counts.iter().map(|(c, n)| (*c, *n)).collect();
    by_freq.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<[u8; 3]> = by_freq.iter().take(256).map(|(c, _)| *c).collect();
    let dist = |a: &[u8; 3], b: &[u8; 3]| -> u32 {
        a.iter().zip(b).map(|(x, y)| (i32::from(*x) - i32::from(*y)).unsigned_abs().pow(2)).sum()
    };
    let index = counts
        .keys()
        .map(|c| {
            let (best, _) =
                palette.iter().enumerate().min_by_key(|(_, p)| dist(c, p)).unwrap_or((0, &[0, 0, 0]));
            (*c, u8::try_from(best).unwrap_or(u8::MAX))
        })
        .collect();
    (palette, index)
}

/// Rewrite the RGB(A) PNG at `path` as a palette PNG in place.
///
/// # Errors
/// The file cannot be read, is not 8-bit RGB/RGBA, or cannot be written.
pub fn to_palette(path: &Path) -> Result<(), PaletteError> {
    let err = |m: String| PaletteError::Io { file: path.display().to_string(), message: m };
    let file = File::open(path).map_err(|e| err(e.to_string()))?;
    let mut reader = png::Decoder::new(file).read_info().map_err(|e| err(e.to_string()))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| err(e.to_string()))?;
    let (w, h) = (info.width, info.height);
    let rgb: Vec<u8> = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgb, png::BitDepth::Eight) => buf[..info.buffer_size()].to_vec(),
        (png::ColorType::Rgba, png::BitDepth::Eight) => {
            buf[..info.buffer_size()].chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
        }
        (c, d) => return Err(err(format!("unsupported PNG colour type {c:?} / depth {d:?}"))),
    };
    let (palette, index) = build_palette(&rgb);
    let pixels: Vec<u8> =
        rgb.chunks_exact(3).map(|p| index.get(&[p[0], p[1], p[2]]).copied().unwrap_or(0)).collect();
    let out = File::create(path).map_err(|e| err(e.to_string()))?;
    let mut enc = png::Encoder::new(BufWriter::new(out), w, h);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
    enc.set_compression(png::Compression::Best);
    enc.set_filter(png::FilterType::NoFilter);
    let mut wr = enc.write_header().map_err(|e| err(e.to_string()))?;
    wr.write_image_data(&pixels).map_err(|e| err(e.to_string()))?;
    wr.finish().map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_map_exactly_and_extra_ones_to_the_nearest() {
        // 300 distinct colours: the 256 most frequent are kept exactly; a rare
        // colour (1, 1, 1) maps to the nearest kept one.
        let mut rgb = Vec::new();
        for i in 0..256u32 {
            let c = [u8::try_from(i).unwrap_or(0), 0, 200];
            for _ in 0..10 {
                rgb.extend_from_slice(&c);
            }
        }
        rgb.extend_from_slice(&[1, 1, 201]);
        let (pal, idx) = build_palette(&rgb);
        assert_eq!(pal.len(), 256);
        assert_eq!(pal[usize::from(idx[&[7, 0, 200]])], [7, 0, 200]);
        assert_eq!(pal[usize::from(idx[&[1, 1, 201]])], [1, 0, 200]);
    }
}
