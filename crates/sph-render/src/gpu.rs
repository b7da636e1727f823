//! Opening a headless device: the best adapter there is, a real GPU before a software one.

use crate::error::{RenderError, Result};

/// An open wgpu device and queue, with what drew: clone it to share it between renderers.
#[derive(Clone)]
pub struct Gpu {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    adapter: wgpu::Adapter,
    info: wgpu::AdapterInfo,
    early_depth_test: bool,
}

impl Gpu {
    /// Opens the best adapter of the backends `WGPU_BACKEND` names (all of them when unset):
    /// discrete GPU, then integrated, then virtual, then CPU (lavapipe, llvmpipe).
    pub fn new() -> Result<Self> {
        let descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        Self::with_backends(descriptor.backends)
    }

    /// Opens the best adapter of the given backends only.
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        descriptor.backends = backends;
        let instance = wgpu::Instance::new(descriptor);
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let adapter = adapters
            .into_iter()
            .max_by_key(|a| preference(&a.get_info()))
            .ok_or_else(|| RenderError::NoAdapter {
                reason: format!("wgpu found none on the backends {backends:?}"),
            })?;
        Self::open(adapter)
    }

    /// Opens the best adapter that can present to `window` (of the backends `WGPU_BACKEND`
    /// names), with the window's surface: a viewer's device. `display` is the windowing
    /// system's connection (winit's owned display handle), which the GL backend needs.
    pub fn for_window(
        window: impl Into<wgpu::SurfaceTarget<'static>>,
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
    ) -> Result<(Self, wgpu::Surface<'static>)> {
        let descriptor = wgpu::InstanceDescriptor::new_with_display_handle_from_env(display);
        let backends = descriptor.backends;
        let instance = wgpu::Instance::new(descriptor);
        let surface = instance
            .create_surface(window)
            .map_err(|e| RenderError::NoAdapter {
                reason: format!("wgpu could not make a surface for the window: {e}"),
            })?;
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let adapter = adapters
            .into_iter()
            .filter(|a| a.is_surface_supported(&surface))
            .max_by_key(|a| preference(&a.get_info()))
            .ok_or_else(|| RenderError::NoAdapter {
                reason: format!("wgpu found none that can draw to a window on {backends:?}"),
            })?;
        Ok((Self::open(adapter)?, surface))
    }

    /// The wgpu device, for drawing beside the renderer (a window's overlay).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The adapter the device was opened on (a window's surface asks it what it supports).
    pub fn adapter(&self) -> &wgpu::Adapter {
        &self.adapter
    }

    /// The wgpu queue the renderer submits to.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    fn open(adapter: wgpu::Adapter) -> Result<Self> {
        let info = adapter.get_info();
        let early_depth_test = adapter
            .features()
            .contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST);
        let required_features = if early_depth_test {
            wgpu::Features::SHADER_EARLY_DEPTH_TEST
        } else {
            wgpu::Features::empty()
        };
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("sph-render"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| RenderError::Device(format!("{} ({:?}): {e}", info.name, info.backend)))?;
        Ok(Self {
            device,
            queue,
            adapter,
            info,
            early_depth_test,
        })
    }

    /// The adapter that draws: name, backend, driver.
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// One line naming the adapter, for logs and image metadata.
    pub fn describe(&self) -> String {
        let i = &self.info;
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }

    /// Whether this adapter draws on the CPU (lavapipe, llvmpipe, WARP).
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// Whether splats may keep the early depth test while writing their own depth.
    pub(crate) fn early_depth_test(&self) -> bool {
        self.early_depth_test
    }
}

fn preference(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 1,
        wgpu::DeviceType::Other => 0,
    };
    // Vulkan's software driver is faster and more complete than GL's.
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 1,
        _ => 0,
    };
    (kind, backend)
}
