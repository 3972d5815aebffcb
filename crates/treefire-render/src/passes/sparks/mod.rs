//! Spark pass ([P17 §7.0.1]): the CPU sparks of [`crate::sparks`] as additive,
//! camera-facing point sprites, depth-tested against the scene.

use crate::gpu;

/// One spark as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SparkInstance {
    /// Position (m) and sprite radius (m).
    pub position_size: [f32; 4],
    /// Temperature (°C), brightness, unused, unused.
    pub heat: [f32; 4],
}

const ATTRIBUTES: [wgpu::VertexAttribute; 2] = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];

/// The spark pass.
pub struct SparkPass {
    pipeline: wgpu::RenderPipeline,
}

impl SparkPass {
    /// Builds the pipeline (additive into HDR, depth tested, not written).
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout, lut: &wgpu::BindGroupLayout) -> Self {
        let module = gpu::shader(device, "sparks", include_str!("sparks.wgsl"));
        let layout = gpu::layout(device, "sparks", &[globals, lut]);
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SparkInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &ATTRIBUTES,
        })];
        let target = gpu::Target {
            format: gpu::HDR_FORMAT,
            blend: Some(gpu::ADDITIVE),
            depth: Some((false, wgpu::CompareFunction::Less)),
        };
        let pipeline =
            gpu::pipeline(device, "sparks", &layout, &module, ("vs_spark", "fs_spark"), &buffers, target, None);
        SparkPass { pipeline }
    }

    /// Draws `count` sparks.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        globals: &wgpu::BindGroup,
        lut: &wgpu::BindGroup,
        instances: &wgpu::Buffer,
        count: u32,
    ) {
        gpu::draw_quads(pass, &self.pipeline, globals, lut, instances, count);
    }
}
