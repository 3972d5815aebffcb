//! Sky gradient and ground plane: one full-screen triangle that also writes the
//! ground's depth.

use crate::gpu;

/// The sky and ground pass.
pub struct SkyPass {
    pipeline: wgpu::RenderPipeline,
}

impl SkyPass {
    /// Builds the pipeline (HDR colour, depth written, always passes).
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let module = gpu::shader(device, "sky", include_str!("sky.wgsl"));
        let layout = gpu::layout(device, "sky", &[globals]);
        let target =
            gpu::Target { format: gpu::HDR_FORMAT, blend: None, depth: Some((true, wgpu::CompareFunction::Always)) };
        let pipeline = gpu::pipeline(device, "sky", &layout, &module, ("vs_fullscreen", "fs_sky"), &[], target, None);
        SkyPass { pipeline }
    }

    /// Draws into the open scene pass.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, globals: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.draw(0..3, 0..1);
    }
}
