//! Point splatting: instanced sphere impostors that write their true depth.

use crate::error::Result;

use super::{GrowableBuffer, STENCIL_MARK, depth_stencil, shader};

/// Bytes per instance: position (3 × f32) and colour (RGBA8).
pub(crate) const INSTANCE_BYTES: u64 = 16;

pub(crate) struct SplatPipeline {
    pipeline: wgpu::RenderPipeline,
    instances: GrowableBuffer,
    count: u32,
}

impl SplatPipeline {
    pub(crate) fn new(
        device: &wgpu::Device,
        globals: &wgpu::BindGroupLayout,
        early_depth_test: bool,
        format: wgpu::TextureFormat,
    ) -> Self {
        let mut source = include_str!("splat.wgsl").to_owned();
        if early_depth_test {
            // Valid because the shader only ever pushes depth back (see vs_main).
            source = source.replace("@fragment", "@early_depth_test(greater_equal) @fragment");
        }
        let module = shader(device, "splat", &source);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("splat"),
            bind_group_layouts: &[Some(globals)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Unorm8x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("splat"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: INSTANCE_BYTES,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: Some(depth_stencil(true, STENCIL_MARK)),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            instances: GrowableBuffer::new(device, "splat instances", wgpu::BufferUsages::VERTEX),
            count: 0,
        }
    }

    /// Uploads this frame's instances: packed words, 4 per particle.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        words: &[u32],
    ) -> Result<()> {
        self.instances
            .write(device, queue, bytemuck::cast_slice(words))?;
        self.count = (words.len() / 4) as u32;
        Ok(())
    }

    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_with(pass, &self.pipeline);
    }

    /// Draws this frame's instances with another pipeline of the same vertex layout.
    pub(crate) fn draw_with(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
    ) {
        if self.count == 0 {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_vertex_buffer(0, self.instances.buffer().slice(..));
        pass.draw(0..4, 0..self.count);
    }
}
