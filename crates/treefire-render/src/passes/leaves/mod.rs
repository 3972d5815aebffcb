//! Leaf pass ([P17 §7.0.3]): instanced quads, one per leaf, coloured and sized
//! by its [`treefire::combustion::LeafState`].

use crate::gpu;

/// One leaf as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LeafInstance {
    /// Centre (m) and half size (m).
    pub position_size: [f32; 4],
    /// Blade normal and a per-leaf random in [0, 1).
    pub normal_seed: [f32; 4],
    /// Dryness, burnt fraction, flaming fraction, temperature (°C).
    pub state: [f32; 4],
}

const ATTRIBUTES: [wgpu::VertexAttribute; 3] = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];

/// The leaf pass.
pub struct LeafPass {
    pipeline: wgpu::RenderPipeline,
}

impl LeafPass {
    /// Builds the pipeline (HDR colour, depth test and write, two-sided).
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout, lut: &wgpu::BindGroupLayout) -> Self {
        let module = gpu::shader(device, "leaves", include_str!("leaves.wgsl"));
        let layout = gpu::layout(device, "leaves", &[globals, lut]);
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LeafInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &ATTRIBUTES,
        })];
        let target =
            gpu::Target { format: gpu::HDR_FORMAT, blend: None, depth: Some((true, wgpu::CompareFunction::Less)) };
        let pipeline =
            gpu::pipeline(device, "leaves", &layout, &module, ("vs_leaf", "fs_leaf"), &buffers, target, None);
        LeafPass { pipeline }
    }

    /// Draws `count` leaves.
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
