//! RGBA images: bytes, PNG files with metadata, and animated GIFs.

use crate::error::{RenderError, Result, invalid, io_error};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// An 8-bit sRGB RGBA image, rows top to bottom, no padding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba: Vec<u8>,
    /// Text metadata written into PNG files (key, value): the adapter that drew, for one.
    pub metadata: Vec<(String, String)>,
}

impl Image {
    /// Wraps bytes; fails unless there are exactly `width * height * 4` of them.
    pub fn new(width: u32, height: u32, rgba: Vec<u8>) -> Result<Self> {
        let expected = width as usize * height as usize * 4;
        if rgba.len() != expected || width == 0 || height == 0 {
            return Err(invalid(format!(
                "image: {width}x{height} needs {expected} RGBA bytes and a non-zero size, got {}",
                rgba.len()
            )));
        }
        Ok(Self {
            width,
            height,
            rgba,
            metadata: Vec::new(),
        })
    }

    /// Reads an 8-bit RGB or RGBA PNG.
    pub fn load_png(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| io_error(path, e))?;
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
        let mut reader = decoder.read_info().map_err(png_read_error)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| png_read_error("image too large"))?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(png_read_error)?;
        if info.bit_depth != png::BitDepth::Eight || info.color_type != png::ColorType::Rgba {
            return Err(png_read_error(format!(
                "{}: expected 8-bit RGBA, got {:?} {:?}",
                path.display(),
                info.bit_depth,
                info.color_type
            )));
        }
        buf.truncate(info.buffer_size());
        Self::new(info.width, info.height, buf)
    }

    /// Writes a PNG with the metadata as text chunks.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        self.check()?;
        let file = File::create(path).map_err(|e| io_error(path, e))?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), self.width, self.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        for (key, value) in &self.metadata {
            encoder
                .add_text_chunk(key.clone(), value.clone())
                .map_err(png_error)?;
        }
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&self.rgba).map_err(png_error)?;
        writer.finish().map_err(png_error)
    }

    /// The RGBA bytes of pixel (x, y), counted from the top left; None outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.rgba.get(i..i + 4)?.try_into().ok()
    }

    /// Fails unless the bytes match the size (the fields are public, so they can disagree).
    fn check(&self) -> Result<()> {
        let expected = self.width as usize * self.height as usize * 4;
        if self.rgba.len() != expected {
            return Err(invalid(format!(
                "image: {}x{} needs {expected} RGBA bytes, it holds {}",
                self.width,
                self.height,
                self.rgba.len()
            )));
        }
        Ok(())
    }
}

fn png_error(e: impl std::fmt::Display) -> RenderError {
    RenderError::Codec {
        format: "PNG",
        message: format!("encoding: {e}"),
    }
}

fn png_read_error(e: impl std::fmt::Display) -> RenderError {
    RenderError::Codec {
        format: "PNG",
        message: format!("decoding: {e}"),
    }
}

fn gif_error(e: impl std::fmt::Display) -> RenderError {
    RenderError::Codec {
        format: "GIF",
        message: format!("encoding: {e}"),
    }
}

/// An animated, looping GIF written frame by frame.
pub struct GifWriter {
    encoder: gif::Encoder<BufWriter<File>>,
    width: u16,
    height: u16,
    delay: u16,
}

impl GifWriter {
    /// Creates `path` for frames of `width × height` (at most 65535 each) shown at `fps` frames
    /// per second, in (0, 100] (GIF delays are whole hundredths of a second, so 100/fps is
    /// rounded). Call [`GifWriter::finish`] to see errors of the last write.
    pub fn create(path: &Path, width: u32, height: u32, fps: f32) -> Result<Self> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            return Err(invalid(format!(
                "gif: frames are at most 65535x65535, got {width}x{height}"
            )));
        };
        if !(0.01..=100.0).contains(&fps) {
            return Err(invalid(format!(
                "gif: fps must be in [0.01, 100], got {fps}"
            )));
        }
        let file = File::create(path).map_err(|e| io_error(path, e))?;
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w, h, &[]).map_err(gif_error)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(gif_error)?;
        Ok(Self {
            encoder,
            width: w,
            height: h,
            delay: (100.0 / fps).round().max(1.0) as u16,
        })
    }

    /// Appends a frame, quantised to 256 colours; it must have the writer's size.
    pub fn push(&mut self, image: &Image) -> Result<()> {
        image.check()?;
        if image.width != u32::from(self.width) || image.height != u32::from(self.height) {
            return Err(invalid(format!(
                "gif: frame is {}x{}, the animation is {}x{}",
                image.width, image.height, self.width, self.height
            )));
        }
        let mut rgba = image.rgba.clone();
        let mut frame = gif::Frame::from_rgba_speed(self.width, self.height, &mut rgba, 10);
        frame.delay = self.delay;
        self.encoder.write_frame(&frame).map_err(gif_error)
    }
    /// Writes the trailer and flushes the file.
    pub fn finish(self) -> Result<()> {
        let mut file = self.encoder.into_inner().map_err(gif_error)?;
        std::io::Write::flush(&mut file).map_err(gif_error)
    }
}
