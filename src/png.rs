//! PNG files from plotters' bitmap backend, encoded by the `png` crate.
//!
//! plotters writes PNG files through the `image` crate (its `bitmap_encoder` feature), which
//! brings decoders for formats this crate never reads and is one of the slowest dependencies
//! to compile. Drawing into an RGB buffer (`BitMapBackend::with_buffer`) and encoding it here
//! gives the same files with `png` alone.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea};

/// Calls `draw` on a `width x height` bitmap and writes the result to `path` as an 8-bit RGB
/// PNG. `draw` should end with `present()`; `encode_error` turns an I/O or encoding failure
/// (described in words, naming `path`) into the caller's error type.
///
/// # Errors
/// The error of `draw`, or `encode_error` of the failure to create or write `path`.
pub fn render_png<E>(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl for<'b> FnOnce(DrawingArea<BitMapBackend<'b>, Shift>) -> Result<(), E>,
    encode_error: impl FnOnce(String) -> E,
) -> Result<(), E> {
    let mut rgb = vec![0u8; 3 * width as usize * height as usize];
    draw(BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area())?;
    let write = || -> Result<(), String> {
        let file = File::create(path).map_err(|e| e.to_string())?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())
    };
    write().map_err(|m| encode_error(format!("{}: {m}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// A red square on white, read back by the `png` decoder: size, colour type and pixels.
    #[test]
    fn writes_a_png_that_decodes_to_what_was_drawn() {
        let dir = std::env::temp_dir().join(format!("torsional-dr-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("square.png");
        render_png(
            &path,
            (20, 10),
            |root| {
                root.fill(&WHITE).map_err(|e| e.to_string())?;
                root.draw(&Rectangle::new([(0, 0), (4, 4)], RED.filled()))
                    .map_err(|e| e.to_string())?;
                root.present().map_err(|e| e.to_string())
            },
            |m| m,
        )
        .unwrap();
        let decoder = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (20, 10));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(&buf[0..3], &[255, 0, 0]);
        let last = 3 * (20 * 10 - 1);
        assert_eq!(&buf[last..last + 3], &[255, 255, 255]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn names_the_path_it_cannot_write() {
        let path = Path::new("/nonexistent-directory-for-this-test/x.png");
        let err = render_png(
            path,
            (2, 2),
            |root| root.present().map_err(|e| e.to_string()),
            |m| m,
        )
        .unwrap_err();
        assert!(err.contains("nonexistent-directory-for-this-test"), "{err}");
    }
}
