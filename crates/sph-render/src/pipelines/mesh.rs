//! Lit triangle meshes in four looks: opaque, the inside of a container, glass, and water.

use super::{
    GrowableBuffer, STENCIL_MARK, STENCIL_WHERE_MARKED, depth_stencil, shader, uniform_layout,
};
use crate::error::{Result, invalid};
use crate::trimesh::TriangleMesh;
use glam::Mat4;

/// How a mesh is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshStyle {
    /// Solid, lit on both sides.
    Opaque,
    /// Only the far walls, seen from inside: a tank that does not hide what it holds.
    Container,
    /// Transparent, more opaque toward grazing angles, drawn after everything else.
    Glass,
}

/// Floats per vertex: position and normal.
const VERTEX_FLOATS: usize = 6;
/// Floats of the per-object uniform (`Object` in mesh.wgsl).
const OBJECT_FLOATS: usize = 24;

/// A mesh in GPU memory, re-uploadable without reallocating when it does not grow.
pub(crate) struct GpuMesh {
    vertices: GrowableBuffer,
    indices: GrowableBuffer,
    index_count: u32,
}

impl GpuMesh {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        Self {
            vertices: GrowableBuffer::new(device, "mesh vertices", wgpu::BufferUsages::VERTEX),
            indices: GrowableBuffer::new(device, "mesh indices", wgpu::BufferUsages::INDEX),
            index_count: 0,
        }
    }

    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &TriangleMesh,
    ) -> Result<()> {
        let index_count = u32::try_from(mesh.indices().len() * 3)
            .map_err(|_| invalid("mesh: at most 2^32 - 1 triangle corners can be drawn"))?;
        // Checked before either buffer changes, so a mesh too large leaves the old one.
        self.vertices
            .check(device, mesh.positions().len() * VERTEX_FLOATS * 4)?;
        self.indices.check(device, mesh.indices().len() * 12)?;
        let mut vertices = Vec::with_capacity(mesh.positions().len() * VERTEX_FLOATS);
        for (p, n) in mesh.positions().iter().zip(mesh.normals()) {
            vertices.extend_from_slice(&[p.x, p.y, p.z, n.x, n.y, n.z]);
        }
        self.vertices
            .write(device, queue, bytemuck::cast_slice(&vertices))?;
        self.indices
            .write(device, queue, bytemuck::cast_slice(mesh.indices()))?;
        self.index_count = index_count;
        Ok(())
    }
}

/// One draw's uniforms and bind group, kept from frame to frame.
struct ObjectSlot {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// A mesh to draw this frame.
pub(crate) struct MeshDraw<'a> {
    pub(crate) mesh: &'a GpuMesh,
    pub(crate) model: Mat4,
    /// Linear RGB and opacity.
    pub(crate) colour: [f32; 4],
    pub(crate) style: MeshStyle,
    /// The reconstructed fluid surface: drawn every frame, never part of the cached background.
    pub(crate) fluid: bool,
}

/// Which of a frame's solid meshes a call draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    /// Every one.
    All,
    /// The colliders (what the cached background shows).
    Background,
    /// The fluid surface only.
    Fluid,
}

impl Part {
    fn takes(self, draw: &MeshDraw<'_>) -> bool {
        match self {
            Part::All => true,
            Part::Background => !draw.fluid,
            Part::Fluid => draw.fluid,
        }
    }
}

pub(crate) struct MeshPipeline {
    opaque: wgpu::RenderPipeline,
    container: wgpu::RenderPipeline,
    opaque_depth: wgpu::RenderPipeline,
    container_depth: wgpu::RenderPipeline,
    glass_back: wgpu::RenderPipeline,
    glass_front: wgpu::RenderPipeline,
    object_layout: wgpu::BindGroupLayout,
    slots: Vec<ObjectSlot>,
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
}

/// Depth-only pipelines of the opaque and container meshes for passes into another colour
/// format (the fluid's depth and thickness).
pub(crate) struct SolidDepth([wgpu::RenderPipeline; 2]);

/// What a pipeline writes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Look {
    /// Shaded colour and depth, marking the stencil with the pass's reference.
    Solid,
    /// Depth only: the cached background's depth laid down again under its copied colour.
    DepthOnly,
    /// Blended over what is drawn, where the stencil equals the pass's reference.
    Glass,
}

struct Variant {
    label: &'static str,
    cull: Option<wgpu::Face>,
    look: Look,
}

impl MeshPipeline {
    pub(crate) fn new(
        device: &wgpu::Device,
        globals: &wgpu::BindGroupLayout,
        format: wgpu::TextureFormat,
    ) -> Self {
        let module = shader(device, "mesh", include_str!("mesh.wgsl"));
        let object_layout = uniform_layout(device, "object", wgpu::ShaderStages::VERTEX_FRAGMENT);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(globals), Some(&object_layout)],
            immediate_size: 0,
        });
        let build = |v: Variant| build_pipeline(device, &layout, &module, v, format);
        Self {
            opaque: build(Variant {
                label: "mesh opaque",
                cull: None,
                look: Look::Solid,
            }),
            container: build(Variant {
                label: "mesh container",
                cull: Some(wgpu::Face::Front),
                look: Look::Solid,
            }),
            opaque_depth: build(Variant {
                label: "mesh opaque depth",
                cull: None,
                look: Look::DepthOnly,
            }),
            container_depth: build(Variant {
                label: "mesh container depth",
                cull: Some(wgpu::Face::Front),
                look: Look::DepthOnly,
            }),
            glass_back: build(Variant {
                label: "mesh glass back",
                cull: Some(wgpu::Face::Front),
                look: Look::Glass,
            }),
            glass_front: build(Variant {
                label: "mesh glass front",
                cull: Some(wgpu::Face::Back),
                look: Look::Glass,
            }),
            object_layout,
            slots: Vec::new(),
            layout,
            module,
        }
    }

    /// The depth-only pipelines for passes that draw into `format`.
    pub(crate) fn depth_pipelines(
        &self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> SolidDepth {
        let build = |label, cull| {
            let look = Look::DepthOnly;
            let v = Variant { label, cull, look };
            build_pipeline(device, &self.layout, &self.module, v, format)
        };
        SolidDepth([
            build("mesh opaque depth (fluid)", None),
            build("mesh container depth (fluid)", Some(wgpu::Face::Front)),
        ])
    }

    /// [`MeshPipeline::draw_depth`] with pipelines from [`MeshPipeline::depth_pipelines`].
    pub(crate) fn draw_depth_with(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: &[MeshDraw<'_>],
        SolidDepth([opaque, container]): &SolidDepth,
    ) {
        self.draw_solids(pass, draws, Part::Background, [opaque, container]);
    }

    /// Writes each draw's uniforms into its slot; call before the pass begins.
    pub(crate) fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draws: &[MeshDraw<'_>],
    ) {
        while self.slots.len() < draws.len() {
            self.slots.push(self.new_slot(device));
        }
        for (draw, slot) in draws.iter().zip(&self.slots) {
            let mut u = [0f32; OBJECT_FLOATS];
            u[..16].copy_from_slice(&draw.model.to_cols_array());
            u[16..20].copy_from_slice(&draw.colour);
            u[20] = f32::from(u8::from(draw.style == MeshStyle::Glass));
            queue.write_buffer(&slot.buffer, 0, bytemuck::cast_slice(&u));
        }
    }

    fn new_slot(&self, device: &wgpu::Device) -> ObjectSlot {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("object"),
            size: (OBJECT_FLOATS * 4) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("object"),
            layout: &self.object_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        ObjectSlot { buffer, bind_group }
    }

    /// Draws `part` of the opaque and container meshes (before the splats).
    pub(crate) fn draw_solid(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: &[MeshDraw<'_>],
        part: Part,
    ) {
        self.draw_solids(pass, draws, part, [&self.opaque, &self.container]);
    }

    /// Lays down the depth of the background's opaque and container meshes, colour untouched.
    pub(crate) fn draw_depth(&self, pass: &mut wgpu::RenderPass<'_>, draws: &[MeshDraw<'_>]) {
        let pipelines = [&self.opaque_depth, &self.container_depth];
        self.draw_solids(pass, draws, Part::Background, pipelines);
    }

    fn draw_solids(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: &[MeshDraw<'_>],
        part: Part,
        [opaque, container]: [&wgpu::RenderPipeline; 2],
    ) {
        for (i, draw) in draws.iter().enumerate() {
            let pipeline = match draw.style {
                MeshStyle::Opaque => opaque,
                MeshStyle::Container => container,
                MeshStyle::Glass => continue,
            };
            if part.takes(draw) {
                self.draw_one(pass, pipeline, i, draw);
            }
        }
    }

    /// Draws the glass meshes, back faces then front faces (after everything opaque).
    pub(crate) fn draw_glass(&self, pass: &mut wgpu::RenderPass<'_>, draws: &[MeshDraw<'_>]) {
        self.draw_glass_faces(pass, draws, &[&self.glass_back, &self.glass_front]);
    }

    /// Draws the glass meshes' back faces only: what water inside a glass is seen against.
    pub(crate) fn draw_glass_back(&self, pass: &mut wgpu::RenderPass<'_>, draws: &[MeshDraw<'_>]) {
        self.draw_glass_faces(pass, draws, &[&self.glass_back]);
    }

    fn draw_glass_faces(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: &[MeshDraw<'_>],
        pipelines: &[&wgpu::RenderPipeline],
    ) {
        for &pipeline in pipelines {
            for (i, draw) in draws.iter().enumerate() {
                if draw.style == MeshStyle::Glass {
                    self.draw_one(pass, pipeline, i, draw);
                }
            }
        }
    }

    fn draw_one(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
        slot: usize,
        draw: &MeshDraw<'_>,
    ) {
        if draw.mesh.index_count == 0 {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_bind_group(1, &self.slots[slot].bind_group, &[]);
        pass.set_vertex_buffer(0, draw.mesh.vertices.buffer().slice(..));
        pass.set_index_buffer(
            draw.mesh.indices.buffer().slice(..),
            wgpu::IndexFormat::Uint32,
        );
        pass.draw_indexed(0..draw.mesh.index_count, 0, 0..1);
    }
}

fn build_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    v: Variant,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let (blend, write_depth, stencil, fragment, colours) = match v.look {
        Look::Solid => (None, true, STENCIL_MARK, "fs_main", wgpu::ColorWrites::ALL),
        Look::DepthOnly => (
            None,
            true,
            wgpu::StencilFaceState::IGNORE,
            "fs_depth",
            wgpu::ColorWrites::empty(),
        ),
        Look::Glass => (
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
            STENCIL_WHERE_MARKED,
            "fs_main",
            wgpu::ColorWrites::ALL,
        ),
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(v.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: (VERTEX_FLOATS * 4) as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: v.cull,
            ..Default::default()
        },
        depth_stencil: Some(depth_stencil(write_depth, stencil)),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend,
                write_mask: colours,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
