//! Branch mesh pass ([P17 §7.0.3]): indexed triangles of every tree with a
//! per-vertex state (char, ember temperature, surface temperature, burnt fraction).

use crate::gpu;

/// One branch-mesh vertex as uploaded.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshVertex {
    /// Current position, m.
    pub position: [f32; 3],
    /// Unit normal of the current surface.
    pub normal: [f32; 3],
    /// Char (0…1), ember temperature (°C, [`crate::glow`]), surface temperature (°C), burnt fraction 1 − M/M0.
    pub state: [f32; 4],
}

const ATTRIBUTES: [wgpu::VertexAttribute; 3] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];

/// The branch-mesh pass.
pub struct MeshPass {
    pipeline: wgpu::RenderPipeline,
}

impl MeshPass {
    /// Builds the pipeline (HDR colour, depth test and write, two-sided).
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout, lut: &wgpu::BindGroupLayout) -> Self {
        let module = gpu::shader(device, "mesh", include_str!("mesh.wgsl"));
        let layout = gpu::layout(device, "mesh", &[globals, lut]);
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &ATTRIBUTES,
        })];
        let target =
            gpu::Target { format: gpu::HDR_FORMAT, blend: None, depth: Some((true, wgpu::CompareFunction::Less)) };
        let pipeline = gpu::pipeline(device, "mesh", &layout, &module, ("vs_mesh", "fs_mesh"), &buffers, target, None);
        MeshPass { pipeline }
    }

    /// Draws `index_count` indices.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        globals: &wgpu::BindGroup,
        lut: &wgpu::BindGroup,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        index_count: u32,
    ) {
        if index_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, lut, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..index_count, 0, 0..1);
    }
}
