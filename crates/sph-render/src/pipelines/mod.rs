//! The GPU pipelines, each beside its shader, and what they share.

pub(crate) mod fluid;
pub(crate) mod mesh;
pub(crate) mod splat;

use crate::error::{Result, invalid};
use glam::{Mat4, Vec3};

/// Formats of the offscreen targets. The stencil marks the pixels the fluid covers, over which
/// the glass is drawn again when the rest of the frame comes from the cached background.
pub(crate) const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24PlusStencil8;

/// The stencil value of a pixel the fluid covers (the background's pixels keep 0).
pub(crate) const FLUID_STENCIL: u32 = 1;

/// Depth tested with `Less`, written or not, and the stencil `face` on both sides.
pub(crate) fn depth_stencil(write: bool, face: wgpu::StencilFaceState) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: wgpu::StencilState {
            front: face,
            back: face,
            read_mask: 0xff,
            write_mask: 0xff,
        },
        bias: Default::default(),
    }
}

/// Marks the pixels drawn with the pass's stencil reference.
pub(crate) const STENCIL_MARK: wgpu::StencilFaceState = wgpu::StencilFaceState {
    compare: wgpu::CompareFunction::Always,
    fail_op: wgpu::StencilOperation::Keep,
    depth_fail_op: wgpu::StencilOperation::Keep,
    pass_op: wgpu::StencilOperation::Replace,
};

/// Draws only where the stencil equals the pass's reference, changing nothing in it.
pub(crate) const STENCIL_WHERE_MARKED: wgpu::StencilFaceState = wgpu::StencilFaceState {
    compare: wgpu::CompareFunction::Equal,
    fail_op: wgpu::StencilOperation::Keep,
    depth_fail_op: wgpu::StencilOperation::Keep,
    pass_op: wgpu::StencilOperation::Keep,
};

/// The lighting code both shaders include.
const LIGHTING: &str = include_str!("lighting.wgsl");

/// The per-frame uniforms (`Globals` in lighting.wgsl).
pub(crate) fn globals(
    view: Mat4,
    proj: Mat4,
    light_world: Vec3,
    splat_radius: f32,
    near: f32,
) -> [f32; 40] {
    let light = view.transform_vector3(light_world).normalize_or_zero();
    let mut g = [0.0; 40];
    g[..16].copy_from_slice(&view.to_cols_array());
    g[16..32].copy_from_slice(&proj.to_cols_array());
    g[32..35].copy_from_slice(&light.to_array());
    g[36] = splat_radius;
    g[37] = near * (1.0 + 1e-4);
    g
}

pub(crate) fn globals_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    uniform_layout(device, "globals", wgpu::ShaderStages::VERTEX_FRAGMENT)
}

pub(crate) fn uniform_layout(
    device: &wgpu::Device,
    label: &str,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    })
}

pub(crate) fn shader(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    let source = format!("{LIGHTING}\n{source}");
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// A GPU buffer that grows (to the next power of two) when asked to hold more; never shrinks,
/// so frames of similar size reuse it.
pub(crate) struct GrowableBuffer {
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowableBuffer {
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
    ) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            buffer: Self::allocate(device, label, usage, 256),
            usage,
            label,
        }
    }

    fn allocate(
        device: &wgpu::Device,
        label: &str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    /// Fails, naming the buffer, if `bytes` exceeds what the adapter allows in one buffer.
    pub(crate) fn check(&self, device: &wgpu::Device, bytes: usize) -> Result<()> {
        let limit = device.limits().max_buffer_size;
        if bytes as u64 > limit {
            return Err(invalid(format!(
                "{}: {bytes} bytes is more than this adapter's {limit}-byte buffers hold",
                self.label
            )));
        }
        Ok(())
    }

    /// Uploads `bytes` (a multiple of 4 long) to the start of the buffer; fails, changing
    /// nothing, beyond the adapter's buffer size.
    pub(crate) fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bytes: &[u8],
    ) -> Result<()> {
        self.check(device, bytes.len())?;
        let needed = bytes.len() as u64;
        if needed > self.buffer.size() {
            let size = needed
                .next_power_of_two()
                .min(device.limits().max_buffer_size);
            self.buffer = Self::allocate(device, self.label, self.usage, size);
        }
        if needed > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        Ok(())
    }

    pub(crate) fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }
}
