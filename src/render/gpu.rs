//! Opening the GPU: the offscreen Vulkan instance, any adapter (lavapipe
//! where there is no GPU), and its device and queue.

use super::{AdapterError, RenderError, offscreen};

/// The device the renderer draws with, and what it is.
pub(super) struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// The adapter's name, backend and kind, e.g.
    /// "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)".
    pub adapter: String,
}

impl Gpu {
    /// Opens the first high-performance adapter on the offscreen instance.
    pub fn open() -> Result<Gpu, RenderError> {
        let instance = offscreen::offscreen_instance()
            .map_err(|error| RenderError::NoAdapter(AdapterError::Instance(error)))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
        }))
        .map_err(|error| RenderError::NoAdapter(AdapterError::Request(error)))?;
        let info = adapter.get_info();
        let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("mocap-interp"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(RenderError::Device)?;
        Ok(Gpu {
            device,
            queue,
            adapter: name,
        })
    }
}
