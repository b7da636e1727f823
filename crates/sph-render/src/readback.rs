//! Reading an image back from the GPU: a mappable buffer its texture is copied into, rows
//! padded to wgpu's 256-byte alignment, returned as tightly packed RGBA.

use crate::error::{RenderError, Result, invalid};
use crate::gpu::Gpu;

/// A buffer that one `width × height` RGBA8 or BGRA8 texture is copied into and read from (the
/// renderer's image, or a window's swapchain image).
pub struct Readback {
    buffer: wgpu::Buffer,
    padded_row: u32,
    width: u32,
    height: u32,
    bgra: bool,
}

impl Readback {
    /// A readback for `width × height` textures of `format` (an 8-bit RGBA or BGRA format);
    /// fails if the buffer would exceed the adapter's largest.
    pub fn new(gpu: &Gpu, width: u32, height: u32, format: wgpu::TextureFormat) -> Result<Self> {
        use wgpu::TextureFormat as F;
        let bgra = match format {
            F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
            F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
            other => {
                return Err(invalid(format!(
                    "readback: format {other:?}: it reads 8-bit RGBA or BGRA images"
                )));
            }
        };
        let padded_row = (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let size = u64::from(padded_row) * u64::from(height);
        let max = gpu.device.limits().max_buffer_size;
        if size > max {
            return Err(invalid(format!(
                "a {width}x{height} image needs a {size}-byte readback buffer; this adapter \
                 allows {max}"
            )));
        }
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            buffer,
            padded_row,
            width,
            height,
            bgra,
        })
    }

    /// Records the copy of `texture` (this readback's size and format) into the buffer.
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

    /// Waits for the copy submitted last and returns its pixels as RGBA rows, top first.
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<u8>> {
        let slice = self.buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = sender.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Device(format!("waiting for the frame: {e}")))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Device(format!("readback never completed: {e}")))?
            .map_err(|e| RenderError::Device(format!("mapping the readback buffer: {e}")))?;
        let row = self.width as usize * 4;
        let rgba = slice.get_mapped_range().map(|mapped| {
            let mut rgba = Vec::with_capacity(row * self.height as usize);
            for chunk in mapped.chunks(self.padded_row as usize) {
                rgba.extend_from_slice(&chunk[..row]);
            }
            if self.bgra {
                rgba.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
            }
            rgba
        });
        // Unmapped whatever happened, so that the next frame can copy into it.
        self.buffer.unmap();
        rgba.map_err(|e| RenderError::Device(format!("reading the readback buffer: {e}")))
    }
}
