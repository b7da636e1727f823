//! Reading the window's swapchain back, for `--record` and screenshots.

use crate::error::{Result, ViewError};
use std::path::Path;

/// A buffer the swapchain image is copied into, to save it as a PNG.
pub(crate) struct Readback {
    buffer: wgpu::Buffer,
    padded_row: u32,
    width: u32,
    height: u32,
    bgra: bool,
}

impl Readback {
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Self {
        let padded_row = (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("swapchain readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        Self {
            buffer,
            padded_row,
            width,
            height,
            bgra,
        }
    }

    /// Records the copy of `texture` (the frame's swapchain image) into the buffer.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy and writes it to `path` as an RGBA PNG.
    pub fn save(&self, device: &wgpu::Device, path: &Path) -> Result<()> {
        let slice = self.buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = sender.send(r);
        });
        let failed = |e: String| ViewError::Render(sph_render::RenderError::Device(e));
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| failed(format!("waiting for the swapchain copy: {e}")))?;
        receiver
            .recv()
            .map_err(|e| failed(e.to_string()))?
            .map_err(|e| failed(format!("mapping the swapchain copy: {e}")))?;
        let row = self.width as usize * 4;
        let rgba = slice.get_mapped_range().map(|mapped| {
            let mut rgba = Vec::with_capacity(row * self.height as usize);
            for chunk in mapped.chunks(self.padded_row as usize) {
                rgba.extend_from_slice(&chunk[..row]);
            }
            rgba
        });
        self.buffer.unmap();
        let mut rgba = rgba.map_err(|e| failed(format!("reading the swapchain copy: {e}")))?;
        if self.bgra {
            rgba.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
        }
        rgba.chunks_exact_mut(4).for_each(|p| p[3] = 255);
        sph_render::Image::new(self.width, self.height, rgba)?.save_png(path)?;
        Ok(())
    }
}
