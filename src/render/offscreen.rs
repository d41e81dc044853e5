//! The Vulkan instance for offscreen rendering: nothing is ever presented,
//! so it is created without presentation (surface and display) extensions.
//!
//! Why it matters: when an application enables `VK_KHR_wayland_surface`,
//! Mesa's device-select layer connects to a Wayland display while it lists
//! the adapters, and where there is none (a server, CI, a container) the
//! Wayland library prints "error: XDG_RUNTIME_DIR is invalid or not set in
//! the environment." to stderr. wgpu enables every surface extension the
//! loader offers, so the instance is made through wgpu-hal with them left out.

use std::ffi::CStr;

/// Instance extensions that only serve showing images on a screen.
const PRESENTATION_EXTENSIONS: [&CStr; 9] = [
    c"VK_KHR_surface",
    c"VK_KHR_xlib_surface",
    c"VK_KHR_xcb_surface",
    c"VK_KHR_wayland_surface",
    c"VK_KHR_display",
    c"VK_KHR_get_display_properties2",
    c"VK_EXT_acquire_drm_display",
    c"VK_EXT_direct_mode_display",
    c"VK_EXT_swapchain_colorspace",
];

/// A wgpu instance on Vulkan without presentation extensions.
pub fn offscreen_instance() -> Result<wgpu::Instance, wgpu::hal::InstanceError> {
    let defaults = wgpu::InstanceDescriptor::new_without_display_handle();
    let descriptor = wgpu::hal::InstanceDescriptor {
        name: "mocap-interp",
        flags: defaults.flags,
        memory_budget_thresholds: defaults.memory_budget_thresholds,
        backend_options: defaults.backend_options,
        telemetry: None,
        display: None,
    };
    let leave_out_presentation: Box<wgpu::hal::vulkan::CreateInstanceCallback> =
        Box::new(|arguments| {
            arguments
                .extensions
                .retain(|name| !PRESENTATION_EXTENSIONS.contains(name));
        });
    // SAFETY: wgpu-hal asks callbacks not to remove extensions because it
    // takes every available one as enabled. The ones removed here are used
    // only to create surfaces and displays, which this program never does
    // (and wgpu-hal's surface constructors check the enabled list first).
    let hal_instance = unsafe {
        wgpu::hal::vulkan::Instance::init_with_callback(&descriptor, Some(leave_out_presentation))
    }?;
    // SAFETY: the instance was just created by wgpu-hal's own Vulkan backend.
    Ok(unsafe { wgpu::Instance::from_hal::<wgpu::hal::api::Vulkan>(hal_instance) })
}
