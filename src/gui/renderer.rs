//! Smooth (anti-aliased) lines, and the software renderers that draw faster without them.
//!
//! egui feathers every shape's edges (an extra strip of translucent triangles); on a
//! software renderer (Mesa's llvmpipe or lavapipe, reached over VNC or in a VM) that
//! strip is a large part of a plot-heavy frame: the 1600×1000 window at 10 minutes in
//! view drew in 64.7 ms with it and 57.3 ms without (the bare window: 54.5 ms). So the
//! window starts without feathering on a software renderer and with it on a GPU; the
//! plots' toolbar has the switch.

use eframe::egui;

/// Whether shapes are feathered (anti-aliased).
pub fn smooth_lines(ctx: &egui::Context) -> bool {
    ctx.tessellation_options(|o| o.feathering)
}

pub fn set_smooth_lines(ctx: &egui::Context, on: bool) {
    ctx.tessellation_options_mut(|o| o.feathering = on);
}

/// Whether an adapter is a software renderer, by its kind or its name.
pub fn is_software(device_type: eframe::wgpu::DeviceType, name: &str) -> bool {
    let name = name.to_lowercase();
    device_type == eframe::wgpu::DeviceType::Cpu
        || ["llvmpipe", "lavapipe", "softpipe", "swiftshader"]
            .iter()
            .any(|s| name.contains(s))
}

/// The window's renderer, if it is a software one: its adapter's name.
pub fn software_renderer(cc: &eframe::CreationContext<'_>) -> Option<String> {
    let info = cc.wgpu_render_state.as_ref()?.adapter.get_info();
    is_software(info.device_type, &info.name).then_some(info.name)
}

/// Starts the window's lines as suit its renderer; returns the software renderer's name.
pub fn configure(cc: &eframe::CreationContext<'_>) -> Option<String> {
    let software = software_renderer(cc);
    set_smooth_lines(&cc.egui_ctx, software.is_none());
    software
}

#[cfg(test)]
mod tests {
    use super::*;
    use eframe::wgpu::DeviceType;

    #[test]
    fn software_renderers_are_known_by_kind_or_name() {
        assert!(is_software(DeviceType::Cpu, "whatever"));
        assert!(is_software(
            DeviceType::Other,
            "llvmpipe (LLVM 19.1.7, 256 bits)"
        ));
        assert!(is_software(DeviceType::Other, "Lavapipe"));
        assert!(!is_software(
            DeviceType::DiscreteGpu,
            "NVIDIA GeForce RTX 3060"
        ));
        assert!(!is_software(
            DeviceType::IntegratedGpu,
            "Intel(R) UHD Graphics 620"
        ));
    }

    #[test]
    fn the_switch_sets_the_feathering() {
        let ctx = egui::Context::default();
        set_smooth_lines(&ctx, false);
        assert!(!smooth_lines(&ctx));
        set_smooth_lines(&ctx, true);
        assert!(smooth_lines(&ctx));
    }
}
