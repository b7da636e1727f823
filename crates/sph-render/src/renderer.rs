//! The headless renderer: offscreen targets, pipelines and buffers made once, reused each frame.

use crate::camera::Camera;
use crate::colour::{Colouring, SPRAY, WATER};
use crate::error::{Result, invalid};
use crate::fluid::FluidLook;
use crate::gpu::Gpu;
use crate::image::Image;
use crate::occlusion::Occlusion;
use crate::pipelines::fluid::{FluidFrame, FluidPipeline};
use crate::pipelines::mesh::{GpuMesh, MeshDraw, MeshPipeline, MeshStyle, Part};
use crate::pipelines::splat::SplatPipeline;
use crate::pipelines::{COLOUR_FORMAT, DEPTH_FORMAT, FLUID_STENCIL, globals, globals_layout};
use crate::readback::Readback;
use crate::spray::{Split, split};
use crate::trimesh::TriangleMesh;
use glam::{Mat4, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Particles drawn as spheres of one radius.
#[derive(Clone, Copy, Debug)]
pub struct Splats<'a> {
    /// Centres in metres.
    pub positions: &'a [Vec3],
    /// Sphere radius in metres (half the particle spacing makes neighbours touch).
    pub radius: f32,
    /// Their colours.
    pub colouring: Colouring<'a>,
}

/// A mesh uploaded once with [`Renderer::add_mesh`]; valid only with that renderer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshId {
    renderer: u64,
    index: usize,
}

/// Tells renderers apart, so that a mesh id is never taken for another renderer's mesh.
static RENDERERS: AtomicU64 = AtomicU64::new(0);

/// An uploaded mesh placed in this frame.
#[derive(Clone, Copy, Debug)]
pub struct Object {
    /// Which mesh.
    pub mesh: MeshId,
    /// Its model-to-world transform; rigid (rotation and translation only: normals are turned
    /// by its upper 3×3 as it is).
    pub pose: Mat4,
    /// sRGB colour and opacity (opacity matters for glass only).
    pub colour: [u8; 4],
    /// How it is drawn.
    pub style: MeshStyle,
}

/// Everything one image shows.
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    /// Where it is seen from.
    pub camera: Camera,
    /// The particles, if drawn as splats.
    pub splats: Option<Splats<'a>>,
    /// Draw the splats as water with this look (screen-space fluid rendering) instead of as
    /// spheres; their colouring is then unused, and so is `surface`.
    pub fluid: Option<FluidLook>,
    /// A reconstructed fluid surface, drawn opaque in `surface_colour`.
    pub surface: Option<&'a TriangleMesh>,
    /// Colour of the surface, sRGB.
    pub surface_colour: [u8; 3],
    /// Colliders and other meshes.
    pub objects: Vec<Object>,
    /// Background colour, sRGB.
    pub background: [u8; 3],
}

impl<'a> Frame<'a> {
    /// An empty frame seen by `camera` on a pale background.
    pub fn new(camera: Camera) -> Self {
        Self {
            camera,
            splats: None,
            fluid: None,
            surface: None,
            surface_colour: [60, 130, 215],
            objects: Vec::new(),
            background: [222, 228, 236],
        }
    }
}

/// Renders [`Frame`]s of a fixed size to RGBA images.
pub struct Renderer {
    id: u64,
    gpu: Gpu,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    colour: wgpu::Texture,
    depth_view: wgpu::TextureView,
    readback: Readback,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    splats: SplatPipeline,
    meshes: MeshPipeline,
    uploaded: Vec<GpuMesh>,
    surface: GpuMesh,
    occlusion: Occlusion,
    background: Option<Background>,
    /// Behind the water of a fluid frame drawn whole: the background, drawn for it alone.
    behind: Option<Background>,
    /// Made for the first fluid frame.
    fluid: Option<FluidPipeline>,
    /// What the previous frame's background showed: a background seen twice is cached.
    last_background: Option<BackgroundKey>,
    /// How the last frame was drawn.
    last_plan: Plan,
    /// Direction toward the light in world space (any finite non-zero length; it is
    /// normalised), a light at infinity.
    pub light: Vec3,
    /// Leave out splats that cannot be seen (hidden behind nearer ones, or off screen) before
    /// drawing. The image is the same; on by default on software adapters, where it makes dense
    /// fluid several times faster to draw, off on GPUs, which reject hidden fragments themselves.
    pub cull_hidden: bool,
    /// Draw only inside this rectangle (x, y, width, height in pixels from the top left; the
    /// rest keeps the background): a window skips what its panel covers. None draws it all.
    pub scissor: Option<[u32; 4]>,
    /// Keep the frame's still part (the background colour, the colliders and the glass, seen
    /// from the same camera in the same light) as an image once two frames in a row show it,
    /// and draw each later frame as a copy of it with only the fluid drawn over it (and the
    /// glass again where the fluid is). The image is the same; on by default. On lavapipe, a
    /// frame of the pour into the glass at 960×720 took 24–30 ms of CPU instead of 41.
    pub cache_background: bool,
}

/// What the cached background shows: a frame may draw over the cache while all of it is the same.
#[derive(Clone, Debug, PartialEq)]
struct BackgroundKey {
    camera: Camera,
    light: Vec3,
    colour: [u8; 3],
    scissor: Option<[u32; 4]>,
    format: wgpu::TextureFormat,
    objects: Vec<(MeshId, Mat4, [u8; 4], MeshStyle)>,
    /// Drawn for the fluid look, with the image behind the water too.
    fluid: bool,
}

impl BackgroundKey {
    fn of(
        frame: &Frame<'_>,
        light: Vec3,
        scissor: Option<[u32; 4]>,
        target: &wgpu::Texture,
    ) -> Self {
        Self {
            camera: frame.camera,
            light,
            colour: frame.background,
            scissor,
            format: target.format(),
            objects: frame
                .objects
                .iter()
                .map(|o| (o.mesh, o.pose, o.colour, o.style))
                .collect(),
            fluid: frame.fluid.is_some() && frame.splats.is_some(),
        }
    }
}

/// The cached background: its image in the target's format, and what it shows.
struct Background {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// The same without the glass's front faces: what the fluid look refracts (the front
    /// faces are drawn over the water afterwards, once), and its image.
    behind_water: wgpu::TextureView,
    _behind_water_image: wgpu::Texture,
    shows: Option<BackgroundKey>,
}

/// How a frame is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Plan {
    /// All of it, in one pass.
    Whole,
    /// The background into the cache first, then as `OverCache`.
    Recache,
    /// A copy of the cached background with the fluid drawn over it.
    OverCache,
}

impl Renderer {
    /// A renderer of `width × height` images on `gpu` (each side 1 to the adapter's limit);
    /// renderers on one `Gpu` share its device.
    pub fn new(gpu: &Gpu, width: u32, height: u32) -> Result<Self> {
        Self::with_format(gpu, width, height, COLOUR_FORMAT)
    }

    /// A renderer that draws in `format`, `Rgba8UnormSrgb` or `Bgra8UnormSrgb` (a window's
    /// swapchain, for [`Renderer::draw_to`]); its images read back as RGBA either way.
    pub fn with_format(
        gpu: &Gpu,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self> {
        use wgpu::TextureFormat::{Bgra8UnormSrgb, Rgba8UnormSrgb};
        if !matches!(format, Rgba8UnormSrgb | Bgra8UnormSrgb) {
            return Err(invalid(format!(
                "renderer: format {format:?}: it draws in Rgba8UnormSrgb or Bgra8UnormSrgb"
            )));
        }
        let gpu = gpu.clone();
        let limits = gpu.device.limits();
        let max = limits.max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(invalid(format!(
                "renderer: image size {width}x{height}: each side must be in 1..={max}"
            )));
        }
        let readback = Readback::new(&gpu, width, height, format)?;
        let device = &gpu.device;
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let colour = target(
            device,
            extent,
            format,
            wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        );
        let depth = target(device, extent, DEPTH_FORMAT, wgpu::TextureUsages::empty());
        let layout = globals_layout(device);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: 160,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        Ok(Self {
            id: RENDERERS.fetch_add(1, Ordering::Relaxed),
            splats: SplatPipeline::new(device, &layout, gpu.early_depth_test(), format),
            meshes: MeshPipeline::new(device, &layout, format),
            format,
            surface: GpuMesh::new(device),
            uploaded: Vec::new(),
            depth_view: depth.create_view(&Default::default()),
            colour,
            readback,
            globals,
            globals_group,
            width,
            height,
            occlusion: Occlusion::new(width, height),
            cull_hidden: gpu.is_software(),
            scissor: None,
            cache_background: true,
            background: None,
            behind: None,
            fluid: None,
            last_background: None,
            last_plan: Plan::Whole,
            gpu,
            light: Vec3::new(0.4, 1.0, 0.6),
        })
    }

    /// The device this renderer draws on.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Image width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Uploads a mesh once (a collider, say) to place in any number of frames; fails if it
    /// exceeds the adapter's buffer size.
    pub fn add_mesh(&mut self, mesh: &TriangleMesh) -> Result<MeshId> {
        let mut gpu_mesh = GpuMesh::new(&self.gpu.device);
        gpu_mesh.upload(&self.gpu.device, &self.gpu.queue, mesh)?;
        self.uploaded.push(gpu_mesh);
        Ok(MeshId {
            renderer: self.id,
            index: self.uploaded.len() - 1,
        })
    }

    /// Draws `frame` and reads the image back. Fails, drawing nothing, on an invalid camera or
    /// light, splat radius, colouring, non-finite particle position, a mesh of another renderer,
    /// or more data than the adapter's buffers hold.
    pub fn render(&mut self, frame: &Frame<'_>) -> Result<Image> {
        let mut encoder = self.encode(frame, None)?;
        self.readback.copy(&mut encoder, &self.colour);
        self.gpu.queue.submit([encoder.finish()]);
        let mut image = Image::new(self.width, self.height, self.readback.read(&self.gpu)?)?;
        image.metadata = vec![
            (
                "Software".into(),
                format!("sphfluid {}", env!("CARGO_PKG_VERSION")),
            ),
            ("Adapter".into(), self.gpu.describe()),
        ];
        Ok(image)
    }

    /// Draws `frame` into `target` (a window's swapchain image) instead of the renderer's own
    /// image. The target has this renderer's size, one 2D layer, one mip level and one sample,
    /// and is a render attachment in [`Renderer::format`], or in its non-sRGB twin with that
    /// format among its view formats (wgpu cannot be asked which: another fails inside wgpu);
    /// with `COPY_DST` usage it can take the cached background (see
    /// [`Renderer::cache_background`]). Fails, drawing nothing, on a target that is none of
    /// these, and as [`Renderer::render`].
    pub fn draw_to(&mut self, frame: &Frame<'_>, target: &wgpu::Texture) -> Result<()> {
        let size = (target.width(), target.height());
        let compatible = target.format().remove_srgb_suffix() == self.format.remove_srgb_suffix();
        let plain = target.dimension() == wgpu::TextureDimension::D2
            && target.depth_or_array_layers() == 1
            && target.mip_level_count() == 1
            && target.sample_count() == 1;
        if size != (self.width, self.height)
            || !compatible
            || !plain
            || !target
                .usage()
                .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
        {
            return Err(invalid(format!(
                "renderer: target {}x{} {:?} ({:?}): it must be a {}x{} render attachment in {:?}, \
                 one 2D layer, one mip level, one sample",
                size.0,
                size.1,
                target.format(),
                target.usage(),
                self.width,
                self.height,
                self.format
            )));
        }
        let encoder = self.encode(frame, Some(target))?;
        self.gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// The colour format it draws in.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Whether the last frame was drawn over the cached background (see
    /// [`Renderer::cache_background`]) rather than whole.
    pub fn drew_over_cache(&self) -> bool {
        self.last_plan != Plan::Whole
    }

    /// Validates `frame`, uploads what it shows and records its passes.
    fn encode(
        &mut self,
        frame: &Frame<'_>,
        target: Option<&wgpu::Texture>,
    ) -> Result<wgpu::CommandEncoder> {
        self.validate(frame)?;
        let view = frame.camera.view();
        let proj = frame
            .camera
            .projection(self.width as f32 / self.height as f32);
        let fluid = frame.fluid.filter(|_| frame.splats.is_some());
        let split;
        let splats = match (fluid, frame.splats) {
            (Some(look), Some(s)) => {
                split = self.upload_fluid(&look, &s)?;
                Some(Splats {
                    positions: &split,
                    radius: s.radius,
                    colouring: Colouring::Uniform(WATER),
                })
            }
            _ => frame.splats,
        };
        let radius = self.upload_splats(splats.as_ref(), view, proj, frame.camera.near)?;
        if let Some(surface) = frame.surface.filter(|_| fluid.is_none()) {
            self.surface
                .upload(&self.gpu.device, &self.gpu.queue, surface)?;
        }
        let g = globals(view, proj, self.light, radius, frame.camera.near);
        self.gpu
            .queue
            .write_buffer(&self.globals, 0, bytemuck::cast_slice(&g));
        let target = target.unwrap_or(&self.colour).clone();
        let plan = self.plan(frame, &target);
        self.last_plan = plan;
        if fluid.is_some() && plan == Plan::Whole {
            self.make_behind(target.format());
        }
        let target_view = target.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.format),
            ..Default::default()
        });
        let draws = mesh_draws(&self.uploaded, &self.surface, frame, fluid.is_none());
        self.meshes
            .prepare(&self.gpu.device, &self.gpu.queue, &draws);
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        let clear = frame.background;
        let cached = match plan {
            Plan::Whole => None,
            Plan::Recache | Plan::OverCache => self.background.as_ref(),
        };
        match (cached, fluid) {
            (Some(cache), look) => {
                if plan == Plan::Recache {
                    self.draw_background(&mut encoder, cache, clear, &draws, fluid.is_some());
                }
                copy(&mut encoder, &cache.texture, &target);
                match look {
                    Some(look) => self.encode_fluid(
                        &mut encoder,
                        &look,
                        cache,
                        &target_view,
                        &draws,
                        frame,
                        proj,
                    ),
                    None => {
                        let mut pass = self.begin_pass(&mut encoder, &target_view, None);
                        pass.set_stencil_reference(FLUID_STENCIL);
                        self.meshes.draw_depth(&mut pass, &draws);
                        self.meshes.draw_solid(&mut pass, &draws, Part::Fluid);
                        self.splats.draw(&mut pass);
                        self.meshes.draw_glass(&mut pass, &draws);
                    }
                }
            }
            (None, Some(look)) => {
                let behind = self.behind.as_ref().expect("made above");
                self.draw_background(&mut encoder, behind, clear, &draws, true);
                if target.usage().contains(wgpu::TextureUsages::COPY_DST) {
                    copy(&mut encoder, &behind.texture, &target);
                } else {
                    self.draw_still(&mut encoder, &target_view, clear, &draws, true);
                }
                self.encode_fluid(
                    &mut encoder,
                    &look,
                    behind,
                    &target_view,
                    &draws,
                    frame,
                    proj,
                );
            }
            (None, None) => {
                let mut pass = self.begin_pass(&mut encoder, &target_view, Some(clear));
                self.meshes.draw_solid(&mut pass, &draws, Part::All);
                self.splats.draw(&mut pass);
                self.meshes.draw_glass(&mut pass, &draws);
            }
        }
        Ok(encoder)
    }

    /// The still part of a frame into `background`, and for the fluid look the same without
    /// the glass's front faces.
    fn draw_background(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        background: &Background,
        clear: [u8; 3],
        draws: &[MeshDraw<'_>],
        fluid: bool,
    ) {
        self.draw_still(encoder, &background.view, clear, draws, true);
        if fluid {
            self.draw_still(encoder, &background.behind_water, clear, draws, false);
        }
    }

    /// The colliders over the background colour, and the glass (its front faces too where
    /// `front`).
    fn draw_still(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        into: &wgpu::TextureView,
        clear: [u8; 3],
        draws: &[MeshDraw<'_>],
        front: bool,
    ) {
        let mut pass = self.begin_pass(encoder, into, Some(clear));
        self.meshes.draw_solid(&mut pass, draws, Part::Background);
        if front {
            self.meshes.draw_glass(&mut pass, draws);
        } else {
            self.meshes.draw_glass_back(&mut pass, draws);
        }
    }

    /// Records the water's passes over `behind` (already copied into the target).
    #[allow(clippy::too_many_arguments)]
    fn encode_fluid(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        look: &FluidLook,
        behind: &Background,
        target: &wgpu::TextureView,
        draws: &[MeshDraw<'_>],
        frame: &Frame<'_>,
        proj: Mat4,
    ) {
        let (Some(fluid), Some(splats)) = (&self.fluid, &frame.splats) else {
            return;
        };
        let view = frame.camera.view();
        let size = (self.width, self.height);
        let Some(bounds) = fluid_bounds(splats, view, proj, size, self.scissor) else {
            return;
        };
        let [r, g, b, _] = linear([
            frame.background[0],
            frame.background[1],
            frame.background[2],
            255,
        ]);
        let fluid_frame = FluidFrame {
            look,
            globals: &self.globals_group,
            draws,
            behind: &behind.behind_water,
            target,
            depth: &self.depth_view,
            scissor: Some(bounds),
            radius: splats.radius,
            focal_y: proj.y_axis.y,
            sky: [r, g, b],
        };
        fluid.encode(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            &fluid_frame,
            &self.splats,
            &self.meshes,
        );
    }

    /// Makes the fluid's pipelines on the first fluid frame, finds the spray, uploads it and the
    /// water's blobs for the thickness, and returns the water's particles (for the depth).
    fn upload_fluid(&mut self, look: &FluidLook, splats: &Splats<'_>) -> Result<Vec<Vec3>> {
        check_splats(splats)?;
        splats.colouring.colours(splats.positions.len())?;
        let positions = splats.positions;
        if self.fluid.is_none() {
            let layout = globals_layout(&self.gpu.device);
            self.fluid = Some(FluidPipeline::new(
                &self.gpu.device,
                &layout,
                &self.meshes,
                self.gpu.early_depth_test(),
                self.format,
                (self.width, self.height),
            ));
        }
        let Split { spray, blobs } = split(positions, splats.radius, look.spray_neighbours);
        let part = |is_spray: bool| -> Vec<Vec3> {
            positions
                .iter()
                .zip(&spray)
                .filter(|&(_, &s)| s == is_spray)
                .map(|(p, _)| *p)
                .collect()
        };
        let (water, drops) = (part(false), part(true));
        let [r, g, b] = SPRAY;
        let colour = u32::from_le_bytes([r, g, b, 255]);
        let words = |points: &[Vec3], colour: u32| -> Vec<u32> {
            points
                .par_iter()
                .flat_map_iter(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits(), colour])
                .collect()
        };
        let fluid = self.fluid.as_mut().expect("made above");
        let blobs: Vec<u32> = blobs.iter().flatten().map(|v| v.to_bits()).collect();
        fluid.upload(
            &self.gpu.device,
            &self.gpu.queue,
            &blobs,
            &words(&drops, colour),
        )?;
        Ok(water)
    }

    /// Makes (or remakes, for another format) the image behind the water of a frame drawn whole.
    fn make_behind(&mut self, format: wgpu::TextureFormat) {
        if self
            .behind
            .as_ref()
            .is_none_or(|b| b.texture.format() != format)
        {
            self.behind = Some(self.new_background(format));
        }
    }

    fn validate(&self, frame: &Frame<'_>) -> Result<()> {
        frame.camera.validate()?;
        if let Some([x, y, w, h]) = self.scissor {
            let inside = u64::from(x) + u64::from(w) <= u64::from(self.width)
                && u64::from(y) + u64::from(h) <= u64::from(self.height);
            if !inside {
                return Err(invalid(format!(
                    "renderer: scissor {x},{y} {w}x{h} must lie within the {}x{} image",
                    self.width, self.height
                )));
            }
        }
        if !(self.light.is_finite() && self.light.length_squared() > 0.0) {
            return Err(invalid(format!(
                "renderer: light must be a finite non-zero direction, got {}",
                self.light
            )));
        }
        if let Some(look) = &frame.fluid {
            look.validate()?;
        }
        if let Some(o) = frame.objects.iter().find(|o| o.mesh.renderer != self.id) {
            return Err(invalid(format!(
                "frame: mesh {:?} was added to another renderer",
                o.mesh
            )));
        }
        Ok(())
    }

    /// Decides how this frame is drawn, and makes the cache's image where it is to be filled.
    fn plan(&mut self, frame: &Frame<'_>, target: &wgpu::Texture) -> Plan {
        let key = BackgroundKey::of(frame, self.light, self.scissor, target);
        let seen_before = self.last_background.as_ref() == Some(&key);
        self.last_background = Some(key.clone());
        if !self.cache_background || !target.usage().contains(wgpu::TextureUsages::COPY_DST) {
            return Plan::Whole;
        }
        if let Some(cache) = &self.background
            && cache.shows.as_ref() == Some(&key)
        {
            return Plan::OverCache;
        }
        if !seen_before {
            return Plan::Whole;
        }
        if self
            .background
            .as_ref()
            .is_none_or(|c| c.texture.format() != target.format())
        {
            self.background = Some(self.new_background(target.format()));
        }
        if let Some(cache) = &mut self.background {
            cache.shows = Some(key);
        }
        Plan::Recache
    }

    fn new_background(&self, format: wgpu::TextureFormat) -> Background {
        let (texture, view) = self.background_image(format);
        let (behind_water_image, behind_water) = self.background_image(format);
        Background {
            texture,
            view,
            behind_water,
            _behind_water_image: behind_water_image,
            shows: None,
        }
    }

    fn background_image(&self, format: wgpu::TextureFormat) -> (wgpu::Texture, wgpu::TextureView) {
        let view_formats: Vec<wgpu::TextureFormat> = (format != self.format)
            .then_some(self.format)
            .into_iter()
            .collect();
        let texture = self.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("background"),
            size: wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &view_formats,
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.format),
            ..Default::default()
        });
        (texture, view)
    }

    /// Sorts the splats front to back (so the early depth test rejects hidden ones) and uploads
    /// them; returns the radius.
    fn upload_splats(
        &mut self,
        splats: Option<&Splats<'_>>,
        view: Mat4,
        proj: Mat4,
        near: f32,
    ) -> Result<f32> {
        let Some(s) = splats else {
            self.splats.upload(&self.gpu.device, &self.gpu.queue, &[])?;
            return Ok(0.0);
        };
        check_splats(s)?;
        let colours = s.colouring.colours(s.positions.len())?;
        let mut order: Vec<(u32, u32)> = s
            .positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let depth = -view.transform_point3(*p).z;
                (depth.max(0.0).to_bits(), i as u32)
            })
            .collect();
        order.par_sort_unstable();
        let mut drawn: Vec<u32> = order.into_iter().map(|(_, i)| i).collect();
        if self.cull_hidden {
            drawn = self
                .occlusion
                .visible(&drawn, s.positions, s.radius, view, proj, near);
        }
        let words: Vec<u32> = drawn
            .par_iter()
            .flat_map_iter(|&i| {
                let p = s.positions[i as usize];
                [
                    p.x.to_bits(),
                    p.y.to_bits(),
                    p.z.to_bits(),
                    colours[i as usize],
                ]
            })
            .collect();
        self.splats
            .upload(&self.gpu.device, &self.gpu.queue, &words)?;
        Ok(s.radius)
    }

    /// Begins a pass into `target` that clears it to `clear` (sRGB) or keeps it (None), with a
    /// cleared depth and stencil, the scissor and the globals set.
    fn begin_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        clear: Option<[u8; 3]>,
    ) -> wgpu::RenderPass<'e> {
        let load = clear.map_or(wgpu::LoadOp::Load, |[r, g, b]| {
            let [r, g, b, _] = linear([r, g, b, 255]);
            wgpu::LoadOp::Clear(wgpu::Color {
                r: f64::from(r),
                g: f64::from(g),
                b: f64::from(b),
                a: 1.0,
            })
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Discard,
                }),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some([x, y, w, h]) = self.scissor {
            pass.set_scissor_rect(x, y, w, h);
        }
        pass.set_bind_group(0, &self.globals_group, &[]);
        pass
    }
}

/// The frame's meshes: its objects, and its surface where `with_surface`.
fn mesh_draws<'m>(
    uploaded: &'m [GpuMesh],
    surface: &'m GpuMesh,
    frame: &Frame<'_>,
    with_surface: bool,
) -> Vec<MeshDraw<'m>> {
    let mut draws: Vec<MeshDraw<'m>> = frame
        .objects
        .iter()
        .map(|o| MeshDraw {
            mesh: &uploaded[o.mesh.index],
            model: o.pose,
            colour: linear(o.colour),
            style: o.style,
            fluid: false,
        })
        .collect();
    if frame.surface.is_some() && with_surface {
        let [r, g, b] = frame.surface_colour;
        draws.push(MeshDraw {
            mesh: surface,
            model: Mat4::IDENTITY,
            colour: linear([r, g, b, 255]),
            style: MeshStyle::Opaque,
            fluid: true,
        });
    }
    draws
}

/// The pixels (x, y, width, height) within `scissor` that the fluid's passes need: those that
/// spheres four times the splats' radius can cover (the thickness's blobs reach that far), or
/// the whole image where one reaches the eye's plane; None where none is in view. A frame
/// that fills a fifth of the image pays for a fifth of its screen-wide passes.
fn fluid_bounds(
    splats: &Splats<'_>,
    view: Mat4,
    proj: Mat4,
    (width, height): (u32, u32),
    scissor: Option<[u32; 4]>,
) -> Option<[u32; 4]> {
    let (w, h) = (width as f32, height as f32);
    let reach = 4.0 * splats.radius;
    // The projection's scale in pixels per unit of lateral offset over depth.
    let scale = (proj.x_axis.x * w).max(proj.y_axis.y * h) / 2.0;
    let whole = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(w, h, 0.0));
    let (lo, hi) = splats
        .positions
        .par_iter()
        .map(|p| {
            let c = view.transform_point3(*p);
            let front = -c.z - reach;
            if front <= 0.0 {
                return whole;
            }
            let ndc = proj.project_point3(c);
            let centre = Vec3::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h, 0.0);
            // A small sphere θ off the axis is (r·f/depth)/cos θ across along the radius; this
            // takes 1/cos²θ = (|c|/depth)², a margin for rounding and for spheres near the eye.
            let stretch = (c.length_squared() / (c.z * c.z)).max(1.0);
            let r = Vec3::new(1.0, 1.0, 0.0) * (reach * scale * stretch / front + 1.0);
            (centre - r, centre + r)
        })
        .reduce(
            || (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    let [sx, sy, sw, sh] = scissor.unwrap_or([0, 0, width, height]);
    let x0 = lo.x.max(sx as f32).floor();
    let y0 = lo.y.max(sy as f32).floor();
    let x1 = hi.x.min((sx + sw) as f32).ceil();
    let y1 = hi.y.min((sy + sh) as f32).ceil();
    (x1 > x0 && y1 > y0).then_some([x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32])
}

/// Fails on a radius that is not a finite positive length, on more particles than a draw
/// takes, or on a position that is not finite.
fn check_splats(s: &Splats<'_>) -> Result<()> {
    if !(s.radius.is_finite() && s.radius > 0.0) {
        return Err(invalid(format!(
            "splats: radius must be finite and > 0 metres, got {}",
            s.radius
        )));
    }
    if u32::try_from(s.positions.len()).is_err() {
        return Err(invalid("splats: at most 2^32 - 1 particles per frame"));
    }
    if let Some(i) = s.positions.par_iter().position_first(|p| !p.is_finite()) {
        return Err(invalid(format!(
            "splats: position {i} is not finite ({})",
            s.positions[i]
        )));
    }
    Ok(())
}

/// Copies all of `from` into `to`, both the renderer's size.
fn copy(encoder: &mut wgpu::CommandEncoder, from: &wgpu::Texture, to: &wgpu::Texture) {
    encoder.copy_texture_to_texture(from.as_image_copy(), to.as_image_copy(), to.size());
}

fn target(
    device: &wgpu::Device,
    size: wgpu::Extent3d,
    format: wgpu::TextureFormat,
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
        view_formats: &[],
    })
}

/// sRGB bytes to linear floats; alpha stays linear.
fn linear(c: [u8; 4]) -> [f32; 4] {
    let f = |v: u8| {
        let s = f32::from(v) / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), f32::from(c[3]) / 255.0]
}
