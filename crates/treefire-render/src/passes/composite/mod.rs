//! Composite and tonemap: HDR scene plus glow, exposure, ACES filmic curve,
//! written to the caller's target format.

use bytemuck::{Pod, Zeroable};

use crate::gpu;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct CompositeUniform {
    p: [f32; 4],
}

/// Tonemap settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneSettings {
    /// Linear exposure multiplier before the curve.
    pub exposure: f32,
    /// Strength of the glow added to the scene.
    pub glow: f32,
}

impl Default for ToneSettings {
    fn default() -> Self {
        ToneSettings { exposure: 1.2, glow: 0.6 }
    }
}

/// The composite pass.
pub struct CompositePass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    group: Option<wgpu::BindGroup>,
    encode_srgb: bool,
    /// Settings, applied every frame.
    pub settings: ToneSettings,
}

impl CompositePass {
    /// Builds the pipeline writing `output_format`.
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout, output_format: wgpu::TextureFormat) -> Self {
        let module = gpu::shader(device, "composite", include_str!("composite.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[
                gpu::texture_entry(0, wgpu::TextureViewDimension::D2),
                gpu::texture_entry(1, wgpu::TextureViewDimension::D2),
                gpu::sampler_entry(2),
                gpu::uniform_entry(3, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pl = gpu::layout(device, "composite", &[globals, &layout]);
        let target = gpu::Target { format: output_format, blend: None, depth: None };
        let pipeline =
            gpu::pipeline(device, "composite", &pl, &module, ("vs_fullscreen", "fs_composite"), &[], target, None);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("composite params"),
            size: std::mem::size_of::<CompositeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        CompositePass {
            pipeline,
            layout,
            uniform,
            group: None,
            encode_srgb: !output_format.is_srgb(),
            settings: ToneSettings::default(),
        }
    }

    /// Forgets the bind group (call when the HDR or glow targets are recreated).
    pub fn invalidate(&mut self) {
        self.group = None;
    }

    /// Encodes the composite into `target`.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        hdr: &wgpu::TextureView,
        glow: &wgpu::TextureView,
        sampler: &wgpu::Sampler,
        target: &wgpu::TextureView,
    ) {
        let s = self.settings;
        let u = CompositeUniform { p: [s.exposure, s.glow, if self.encode_srgb { 1.0 } else { 0.0 }, 0.0] };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        let group = self.group.get_or_insert_with(|| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("composite"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(hdr) },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(glow) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
                    wgpu::BindGroupEntry { binding: 3, resource: self.uniform.as_entire_binding() },
                ],
            })
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("composite"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &*group, &[]);
        pass.draw(0..3, 0..1);
    }
}
