//! Screen-space fluid rendering's passes: thickness (every sphere, half size), the nearest
//! sphere's depth (full size), its half-size copy, the depth filter and the surface's normals
//! and smoothed thickness (half size), and the composite over what lies behind (full size).

use super::mesh::{MeshDraw, MeshPipeline, SolidDepth};
use super::splat::SplatPipeline;
use super::{DEPTH_FORMAT, FLUID_STENCIL, STENCIL_MARK, STENCIL_WHERE_MARKED, depth_stencil};
use super::{GrowableBuffer, shader};
use crate::error::Result;
use crate::fluid::{FluidLook, FluidOutput};

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
const THICKNESS: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// The half-size surface: normal x and y (view space), eye depth, thickness.
const SURFACE: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Bytes of the uniform (`FluidParams` in fluid.wgsl).
const PARAMS_BYTES: u64 = 80;
/// The filter's σ is held to this many pixels: a close view smooths over fewer radii.
const MAX_SIGMA_PIXELS: f32 = 32.0;

/// What a fluid frame is drawn from and into.
pub(crate) struct FluidFrame<'a> {
    pub(crate) look: &'a FluidLook,
    pub(crate) globals: &'a wgpu::BindGroup,
    pub(crate) draws: &'a [MeshDraw<'a>],
    /// The image of everything but the water, sampled for refraction.
    pub(crate) behind: &'a wgpu::TextureView,
    pub(crate) target: &'a wgpu::TextureView,
    /// The frame's depth and stencil, full size.
    pub(crate) depth: &'a wgpu::TextureView,
    pub(crate) scissor: Option<[u32; 4]>,
    /// Splat radius (m), the projection's y scale, and the linear background colour.
    pub(crate) radius: f32,
    pub(crate) focal_y: f32,
    pub(crate) sky: [f32; 3],
}

/// The fluid's own images, sized to the renderer's.
struct Targets {
    width: u32,
    height: u32,
    /// The nearest sphere's eye depth, full size.
    raw: wgpu::TextureView,
    /// Half-size eye depth, ping-ponged by the filter; the result is always in the first.
    depth: [wgpu::TextureView; 2],
    surface: wgpu::TextureView,
    thickness: wgpu::TextureView,
    /// The colliders' depth at half size, for the thickness.
    half_depth: wgpu::TextureView,
}

pub(crate) struct FluidPipeline {
    depth: wgpu::RenderPipeline,
    thickness: wgpu::RenderPipeline,
    filter_x: wgpu::RenderPipeline,
    filter_y: wgpu::RenderPipeline,
    downsample: wgpu::RenderPipeline,
    surface: wgpu::RenderPipeline,
    composite: wgpu::RenderPipeline,
    solids_depth: SolidDepth,
    solids_thickness: SolidDepth,
    /// The bindings of the depth's passes, of the surface's and of the composite's.
    layout: wgpu::BindGroupLayout,
    surface_layout: wgpu::BindGroupLayout,
    composite_layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    sampler: wgpu::Sampler,
    /// The water's blobs (centre and radius), for the thickness (the splats' own list leaves
    /// out hidden ones).
    blobs: GrowableBuffer,
    blob_count: u32,
    /// The spray, drawn as splats.
    spray: SplatPipeline,
    targets: Targets,
}

impl FluidPipeline {
    pub(crate) fn new(
        device: &wgpu::Device,
        globals: &wgpu::BindGroupLayout,
        meshes: &MeshPipeline,
        early_depth_test: bool,
        format: wgpu::TextureFormat,
        (width, height): (u32, u32),
    ) -> Self {
        let mut source = format!(
            "{}\n{}",
            include_str!("splat.wgsl"),
            include_str!("fluid.wgsl")
        );
        if early_depth_test {
            // Valid as for the splats: the depth written is never nearer than the quad's.
            source = source.replace(
                "@fragment\nfn fs_fluid_depth",
                "@early_depth_test(greater_equal) @fragment\nfn fs_fluid_depth",
            );
        }
        let module = shader(device, "fluid", &source);
        let layout = bind_layout(device, &[UNIFORM, DEPTH_IN]);
        let surface_layout = bind_layout(device, &[UNIFORM, DEPTH_IN, THICKNESS_IN, SAMPLER]);
        let composite_layout = bind_layout(device, &[UNIFORM, BEHIND, SAMPLER, SURFACE_IN, RAW]);
        let splat_layout = pipeline_layout(device, &[globals]);
        let screen_layout = pipeline_layout(device, &[globals, &layout]);
        let surface_pipeline_layout = pipeline_layout(device, &[globals, &surface_layout]);
        let final_layout = pipeline_layout(device, &[globals, &composite_layout]);
        let build = |b: Build<'_>| build(device, &module, b);
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::REPLACE,
        };
        let no_depth_test = wgpu::DepthStencilState {
            depth_compare: Some(wgpu::CompareFunction::Always),
            ..depth_stencil(false, STENCIL_WHERE_MARKED)
        };
        Self {
            depth: build(Build {
                label: "fluid depth",
                layout: &splat_layout,
                vertex: Vertex::Splat,
                fragment: "fs_fluid_depth",
                format: DEPTH,
                blend: None,
                depth: Some(depth_stencil(true, STENCIL_MARK)),
            }),
            thickness: build(Build {
                label: "fluid thickness",
                layout: &splat_layout,
                vertex: Vertex::Blob,
                fragment: "fs_thickness",
                format: THICKNESS,
                blend: Some(additive),
                depth: Some(depth_stencil(false, wgpu::StencilFaceState::IGNORE)),
            }),
            filter_x: build(Build {
                label: "fluid filter x",
                layout: &screen_layout,
                vertex: Vertex::Screen,
                fragment: "fs_filter_x",
                format: DEPTH,
                blend: None,
                depth: None,
            }),
            filter_y: build(Build {
                label: "fluid filter y",
                layout: &screen_layout,
                vertex: Vertex::Screen,
                fragment: "fs_filter_y",
                format: DEPTH,
                blend: None,
                depth: None,
            }),
            downsample: build(Build {
                label: "fluid downsample",
                layout: &screen_layout,
                vertex: Vertex::Screen,
                fragment: "fs_downsample",
                format: DEPTH,
                blend: None,
                depth: None,
            }),
            surface: build(Build {
                label: "fluid surface",
                layout: &surface_pipeline_layout,
                vertex: Vertex::Screen,
                fragment: "fs_surface",
                format: SURFACE,
                blend: None,
                depth: None,
            }),
            composite: build(Build {
                label: "fluid composite",
                layout: &final_layout,
                vertex: Vertex::Screen,
                fragment: "fs_composite",
                format,
                blend: None,
                depth: Some(no_depth_test),
            }),
            solids_depth: meshes.depth_pipelines(device, DEPTH),
            solids_thickness: meshes.depth_pipelines(device, THICKNESS),
            params: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fluid"),
                size: PARAMS_BYTES,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("fluid"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            }),
            layout,
            surface_layout,
            composite_layout,
            blobs: GrowableBuffer::new(device, "fluid blobs", wgpu::BufferUsages::VERTEX),
            blob_count: 0,
            spray: SplatPipeline::new(device, globals, early_depth_test, format),
            targets: Targets::new(device, width, height),
        }
    }

    /// Uploads the water's blobs (4 words each: centre and radius, as f32), for the thickness,
    /// and the spray (as the splats' words), to draw as splats.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        blobs: &[u32],
        spray: &[u32],
    ) -> Result<()> {
        self.blobs.check(device, std::mem::size_of_val(blobs))?;
        self.spray.upload(device, queue, spray)?;
        self.blobs
            .write(device, queue, bytemuck::cast_slice(blobs))?;
        self.blob_count = (blobs.len() / 4) as u32;
        Ok(())
    }

    /// Records the fluid's passes and the composite into `frame.target`, then `glass` over it
    /// in the composite's pass (where the stencil marks fluid).
    pub(crate) fn encode(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FluidFrame<'_>,
        splats: &SplatPipeline,
        meshes: &MeshPipeline,
    ) {
        queue.write_buffer(&self.params, 0, bytemuck::cast_slice(&self.uniform(frame)));
        let t = &self.targets;
        let half = frame.scissor.map(|s| half_scissor(s, t.width, t.height));
        {
            let mut pass = begin(encoder, &t.thickness, Some(&t.half_depth), half);
            pass.set_bind_group(0, frame.globals, &[]);
            meshes.draw_depth_with(&mut pass, frame.draws, &self.solids_thickness);
            if self.blob_count > 0 {
                pass.set_pipeline(&self.thickness);
                pass.set_vertex_buffer(0, self.blobs.buffer().slice(..));
                pass.draw(0..4, 0..self.blob_count);
            }
        }
        {
            let mut pass = begin(encoder, &t.raw, Some(frame.depth), frame.scissor);
            pass.set_bind_group(0, frame.globals, &[]);
            pass.set_stencil_reference(FLUID_STENCIL);
            meshes.draw_depth_with(&mut pass, frame.draws, &self.solids_depth);
            splats.draw_with(&mut pass, &self.depth);
        }
        let from_raw = self.bind_group(device, &t.raw);
        let from_first = self.bind_group(device, &t.depth[0]);
        let from_second = self.bind_group(device, &t.depth[1]);
        let mut screen = |pipeline, group, into| {
            let mut pass = begin(encoder, into, None, half);
            pass.set_bind_group(0, frame.globals, &[]);
            pass.set_bind_group(1, group, &[]);
            pass.set_pipeline(pipeline);
            pass.draw(0..3, 0..1);
        };
        screen(&self.downsample, &from_raw, &t.depth[0]);
        for _ in 0..frame.look.iterations {
            screen(&self.filter_x, &from_first, &t.depth[1]);
            screen(&self.filter_y, &from_second, &t.depth[0]);
        }
        let surface = self.surface_group(device);
        screen(&self.surface, &surface, &t.surface);
        let composite = self.composite_group(device, frame.behind);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("fluid composite"),
            color_attachments: &[Some(attachment(frame.target, wgpu::LoadOp::Load))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: frame.depth,
                depth_ops: Some(keep()),
                stencil_ops: Some(keep()),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some([x, y, w, h]) = frame.scissor {
            pass.set_scissor_rect(x, y, w, h);
        }
        pass.set_bind_group(0, frame.globals, &[]);
        pass.set_bind_group(1, &composite, &[]);
        pass.set_stencil_reference(FLUID_STENCIL);
        pass.set_pipeline(&self.composite);
        pass.draw(0..3, 0..1);
        self.spray.draw(&mut pass);
        meshes.draw_glass(&mut pass, frame.draws);
    }

    fn uniform(&self, frame: &FluidFrame<'_>) -> [f32; 20] {
        let look = frame.look;
        let height = self.targets.height as f32;
        // Pixels of the full-size image; the filter works at half size.
        let radius_at_one_metre = frame.radius * frame.focal_y * height / 2.0;
        let sigma_at_one_metre = look.filter_radius * radius_at_one_metre / 2.0;
        let output = match look.output {
            FluidOutput::Water => 0.0,
            FluidOutput::Normals => 1.0,
            FluidOutput::Thickness => 2.0,
        };
        let [r, g, b] = look.absorption;
        let [sr, sg, sb] = frame.sky;
        [
            sigma_at_one_metre,
            look.filter_range * frame.radius,
            MAX_SIGMA_PIXELS / 2.0,
            radius_at_one_metre,
            r,
            g,
            b,
            look.thickness_scale,
            look.refraction,
            output,
            self.targets.width as f32,
            height,
            sr,
            sg,
            sb,
            0.0,
            self.targets.width.div_ceil(2) as f32,
            self.targets.height.div_ceil(2) as f32,
            0.0,
            0.0,
        ]
    }

    fn uniform_binding(&self) -> (u32, wgpu::BindingResource<'_>) {
        let buffer = self.params.as_entire_buffer_binding();
        (UNIFORM.0, wgpu::BindingResource::Buffer(buffer))
    }

    /// The depth's passes' bindings, reading `depth`.
    fn bind_group(&self, device: &wgpu::Device, depth: &wgpu::TextureView) -> wgpu::BindGroup {
        let resources = [
            self.uniform_binding(),
            (DEPTH_IN.0, wgpu::BindingResource::TextureView(depth)),
        ];
        group(device, &self.layout, resources)
    }

    /// The surface pass's bindings: the filtered depth and the thickness.
    fn surface_group(&self, device: &wgpu::Device) -> wgpu::BindGroup {
        let t = &self.targets;
        let resources = [
            self.uniform_binding(),
            (DEPTH_IN.0, wgpu::BindingResource::TextureView(&t.depth[0])),
            (
                THICKNESS_IN.0,
                wgpu::BindingResource::TextureView(&t.thickness),
            ),
            (SAMPLER.0, wgpu::BindingResource::Sampler(&self.sampler)),
        ];
        group(device, &self.surface_layout, resources)
    }

    /// The composite's bindings: `behind`, the surface and the full-size depth.
    fn composite_group(
        &self,
        device: &wgpu::Device,
        behind: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        let t = &self.targets;
        let resources = [
            self.uniform_binding(),
            (BEHIND.0, wgpu::BindingResource::TextureView(behind)),
            (SAMPLER.0, wgpu::BindingResource::Sampler(&self.sampler)),
            (SURFACE_IN.0, wgpu::BindingResource::TextureView(&t.surface)),
            (RAW.0, wgpu::BindingResource::TextureView(&t.raw)),
        ];
        group(device, &self.composite_layout, resources)
    }
}

fn group<const N: usize>(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    resources: [(u32, wgpu::BindingResource<'_>); N],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = resources
        .into_iter()
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("fluid"),
        layout,
        entries: &entries,
    })
}

impl Targets {
    fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let (half_w, half_h) = (width.div_ceil(2), height.div_ceil(2));
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let half = (half_w, half_h);
        Self {
            width,
            height,
            raw: texture(device, (width, height), DEPTH, sampled),
            depth: [
                texture(device, half, DEPTH, sampled),
                texture(device, half, DEPTH, sampled),
            ],
            surface: texture(device, half, SURFACE, sampled),
            thickness: texture(device, half, THICKNESS, sampled),
            half_depth: texture(
                device,
                (half_w, half_h),
                DEPTH_FORMAT,
                wgpu::TextureUsages::empty(),
            ),
        }
    }
}

/// The scissor of a full-size image on the half-size one: every half pixel it touches.
fn half_scissor([x, y, w, h]: [u32; 4], width: u32, height: u32) -> [u32; 4] {
    let (x0, y0) = (x / 2, y / 2);
    let x1 = (x + w).div_ceil(2).min(width.div_ceil(2));
    let y1 = (y + h).div_ceil(2).min(height.div_ceil(2));
    [x0, y0, x1 - x0, y1 - y0]
}

fn texture(
    device: &wgpu::Device,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    extra: wgpu::TextureUsages,
) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("fluid"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

fn keep<V>() -> wgpu::Operations<V> {
    wgpu::Operations {
        load: wgpu::LoadOp::Load,
        store: wgpu::StoreOp::Store,
    }
}

fn attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// A pass that clears `colour` to 0 (no fluid) and, if given, `depth` and its stencil.
fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    colour: &wgpu::TextureView,
    depth: Option<&wgpu::TextureView>,
    scissor: Option<[u32; 4]>,
) -> wgpu::RenderPass<'e> {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("fluid"),
        color_attachments: &[Some(attachment(
            colour,
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
        ))],
        depth_stencil_attachment: depth.map(|view| wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(0),
                store: wgpu::StoreOp::Store,
            }),
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some([x, y, w, h]) = scissor {
        pass.set_scissor_rect(x, y, w, h);
    }
    pass
}

fn pipeline_layout(
    device: &wgpu::Device,
    groups: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().copied().map(Some).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("fluid"),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// A binding of fluid.wgsl's group 1: its number and what it holds.
type Binding = (u32, Kind);

#[derive(Clone, Copy)]
enum Kind {
    Uniform,
    /// A float texture, filterable or not.
    Texture(bool),
    Sampler,
}

const UNIFORM: Binding = (0, Kind::Uniform);
const DEPTH_IN: Binding = (1, Kind::Texture(false));
const THICKNESS_IN: Binding = (2, Kind::Texture(true));
const BEHIND: Binding = (3, Kind::Texture(true));
const SAMPLER: Binding = (4, Kind::Sampler);
const SURFACE_IN: Binding = (5, Kind::Texture(false));
const RAW: Binding = (6, Kind::Texture(false));

fn bind_layout(device: &wgpu::Device, bindings: &[Binding]) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .map(|&(binding, kind)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: binding_type(kind),
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("fluid"),
        entries: &entries,
    })
}

fn binding_type(kind: Kind) -> wgpu::BindingType {
    match kind {
        Kind::Uniform => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        Kind::Texture(filterable) => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        Kind::Sampler => wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
    }
}

struct Build<'a> {
    label: &'static str,
    layout: &'a wgpu::PipelineLayout,
    vertex: Vertex,
    fragment: &'static str,
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
    depth: Option<wgpu::DepthStencilState>,
}

/// What a pipeline draws.
#[derive(Clone, Copy, PartialEq)]
enum Vertex {
    /// The splats' sphere impostors (position and colour per instance).
    Splat,
    /// Sphere impostors of their own radius (position and radius per instance).
    Blob,
    /// One triangle over the screen.
    Screen,
}

fn build(device: &wgpu::Device, module: &wgpu::ShaderModule, b: Build<'_>) -> wgpu::RenderPipeline {
    let splat = wgpu::vertex_attr_array![0 => Float32x3, 1 => Unorm8x4];
    let blob = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32];
    let instances = |attributes| {
        [Some(wgpu::VertexBufferLayout {
            array_stride: super::splat::INSTANCE_BYTES,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes,
        })]
    };
    let strip = wgpu::PrimitiveTopology::TriangleStrip;
    let (entry, layouts, topology) = match b.vertex {
        Vertex::Splat => ("vs_main", instances(&splat), strip),
        Vertex::Blob => ("vs_blob", instances(&blob), strip),
        Vertex::Screen => ("vs_screen", [None], wgpu::PrimitiveTopology::TriangleList),
    };
    let buffers: &[_] = if b.vertex == Vertex::Screen {
        &[]
    } else {
        &layouts
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(b.label),
        layout: Some(b.layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology,
            ..Default::default()
        },
        depth_stencil: b.depth,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(b.fragment),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: b.format,
                blend: b.blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
