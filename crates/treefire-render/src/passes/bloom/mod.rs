//! Bloom ([P17 §7.0.1]): bright pass into a half-resolution target, then a
//! separable two-pass Gaussian blur (horizontal A → B, vertical B → A).

use bytemuck::{Pod, Zeroable};

use crate::gpu;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct BloomUniform {
    dir: [f32; 4],
}

/// Bright-pass threshold on the HDR colour (peak channel), linear units.
const THRESHOLD: f32 = 0.9;
/// Gaussian sigma in half-resolution texels per 100 px of output height.
const SIGMA_PER_100PX: f32 = 1.1;

/// The bloom pass and its two half-resolution targets.
pub struct BloomPass {
    bright: wgpu::RenderPipeline,
    blur: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniforms: [wgpu::Buffer; 3],
    targets: [(wgpu::Texture, wgpu::TextureView); 2],
    groups: Option<[wgpu::BindGroup; 3]>,
    size: (u32, u32),
}

impl BloomPass {
    /// Builds the pipelines and half-resolution targets for a `width` × `height` output.
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout, width: u32, height: u32) -> Self {
        let module = gpu::shader(device, "bloom", include_str!("bloom.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("bloom"),
            entries: &[
                gpu::texture_entry(0, wgpu::TextureViewDimension::D2),
                gpu::sampler_entry(1),
                gpu::uniform_entry(2, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pl = gpu::layout(device, "bloom", &[globals, &layout]);
        let t = || gpu::Target { format: gpu::HDR_FORMAT, blend: None, depth: None };
        let bright =
            gpu::pipeline(device, "bloom bright", &pl, &module, ("vs_fullscreen", "fs_bright"), &[], t(), None);
        let blur = gpu::pipeline(device, "bloom blur", &pl, &module, ("vs_fullscreen", "fs_blur"), &[], t(), None);
        let uniforms = std::array::from_fn(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("bloom params"),
                size: std::mem::size_of::<BloomUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let (hw, hh) = half_size(width, height);
        let targets = [target(device, hw, hh), target(device, hw, hh)];
        BloomPass { bright, blur, layout, uniforms, targets, groups: None, size: (width, height) }
    }

    /// Recreates the half-resolution targets for a new output size.
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        let (hw, hh) = half_size(width, height);
        self.targets = [target(device, hw, hh), target(device, hw, hh)];
        self.groups = None;
        self.size = (width, height);
    }

    /// The blurred glow (half resolution), valid after [`BloomPass::encode`].
    pub fn result(&self) -> &wgpu::TextureView {
        &self.targets[0].1
    }

    /// Writes the per-pass parameters (call once per frame before encoding).
    pub fn write_params(&self, queue: &wgpu::Queue) {
        let (hw, hh) = half_size(self.size.0, self.size.1);
        let sigma = SIGMA_PER_100PX * self.size.1 as f32 / 100.0;
        let p = [
            [0.0, 0.0, sigma, THRESHOLD],
            [1.0 / hw as f32, 0.0, sigma, THRESHOLD],
            [0.0, 1.0 / hh as f32, sigma, THRESHOLD],
        ];
        for (u, dir) in self.uniforms.iter().zip(p) {
            queue.write_buffer(u, 0, bytemuck::bytes_of(&BloomUniform { dir }));
        }
    }

    /// Encodes bright pass and both blurs reading `hdr`.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        hdr: &wgpu::TextureView,
        sampler: &wgpu::Sampler,
    ) {
        let groups = self.groups.get_or_insert_with(|| {
            let make = |src: &wgpu::TextureView, u: &wgpu::Buffer| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("bloom"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(src) },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(sampler) },
                        wgpu::BindGroupEntry { binding: 2, resource: u.as_entire_binding() },
                    ],
                })
            };
            [
                make(hdr, &self.uniforms[0]),
                make(&self.targets[0].1, &self.uniforms[1]),
                make(&self.targets[1].1, &self.uniforms[2]),
            ]
        });
        let steps = [(&self.bright, 0usize, 0usize), (&self.blur, 1, 1), (&self.blur, 2, 0)];
        for (pipeline, group, out) in steps {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("bloom"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets[out].1,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, globals, &[]);
            pass.set_bind_group(1, &groups[group], &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

fn half_size(w: u32, h: u32) -> (u32, u32) {
    (w.div_ceil(2).max(1), h.div_ceil(2).max(1))
}

fn target(device: &wgpu::Device, w: u32, h: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("bloom"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: gpu::HDR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}
