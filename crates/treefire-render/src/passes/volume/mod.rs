//! Volumetric fire pass ([P17 §7.0.1]): the fluid's temperature excess and
//! smoke, uploaded each frame as one two-channel 3D texture (half floats), ray
//! marched in a full-screen pass against the scene depth.

use bytemuck::{Pod, Zeroable};
use treefire::fluid::FluidSolver;

use crate::gpu;

/// Volume settings (see `volume.wgsl` and docs/architecture.md "Renderer").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeSettings {
    /// Multiplier on the Kirchhoff emission σ_a·B(T) (1 = physical; the exposure is in the LUT).
    pub emission_gain: f32,
    /// Soot absorption coefficient of fully flaming air, m⁻¹.
    pub flame_extinction: f32,
    /// Smoke extinction per unit smoke density, m⁻¹.
    pub smoke_extinction: f32,
    /// Single-scattering albedo of smoke (dark soot: low).
    pub smoke_albedo: f32,
    /// Temperature where air starts to carry flame soot, °C.
    pub flame_low: f32,
    /// Temperature where air carries the full flame soot, °C.
    pub flame_high: f32,
    /// March step in scalar cells.
    pub step_cells: f32,
}

impl Default for VolumeSettings {
    fn default() -> Self {
        // Soot absorption of luminous wood/hydrocarbon flames is of order 1 m⁻¹ (0.1–10 m⁻¹
        // by soot loading), so a 0.5 m flame is semi-transparent (τ ≈ 0.5–1). Soot forms in
        // the burning gas above ~500 °C. Smoke: 1.2 m⁻¹ per unit density with albedo 0.25
        // (black soot smoke, mostly absorbing) makes S ≈ 1–2 over ~0.5 m a dark plume.
        VolumeSettings {
            emission_gain: 1.0,
            flame_extinction: 1.5,
            smoke_extinction: 1.2,
            smoke_albedo: 0.25,
            flame_low: 500.0,
            flame_high: 900.0,
            step_cells: 1.0,
        }
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct VolumeUniform {
    origin: [f32; 4],
    size: [f32; 4],
    fire: [f32; 4],
    misc: [f32; 4],
}

/// Most march steps per pixel.
const MAX_STEPS: f32 = 384.0;

/// The volume pass and its grid texture.
pub struct VolumePass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    grid: wgpu::Texture,
    grid_view: wgpu::TextureView,
    dims: [u32; 3],
    staging: Vec<u16>,
    bind_group: Option<wgpu::BindGroup>,
    active: bool,
    /// Settings, applied at the next upload.
    pub settings: VolumeSettings,
}

impl VolumePass {
    /// Builds the pipeline (blends radiance + transmittance into HDR, no depth attachment).
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let module = gpu::shader(device, "volume", include_str!("volume.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("volume"),
            entries: &[
                gpu::uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                gpu::texture_entry(1, wgpu::TextureViewDimension::D3),
                gpu::sampler_entry(2),
                gpu::texture_entry(3, wgpu::TextureViewDimension::D2),
                gpu::depth_entry(4),
            ],
        });
        let pl = gpu::layout(device, "volume", &[globals, &layout]);
        let blend = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::SrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::Zero,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let target = gpu::Target { format: gpu::HDR_FORMAT, blend: Some(blend), depth: None };
        let pipeline = gpu::pipeline(device, "volume", &pl, &module, ("vs_fullscreen", "fs_volume"), &[], target, None);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("volume params"),
            size: std::mem::size_of::<VolumeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (grid, grid_view) = grid_texture(device, [1, 1, 1]);
        VolumePass {
            pipeline,
            layout,
            uniform,
            grid,
            grid_view,
            dims: [1, 1, 1],
            staging: Vec::new(),
            bind_group: None,
            active: false,
            settings: VolumeSettings::default(),
        }
    }

    /// Uploads the fire's T − T_amb and smoke, and the march parameters.
    /// Reallocates the texture only when the grid size changes.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, fluid: &FluidSolver) {
        let domain = fluid.domain();
        let sd = domain.scalar_dims();
        let dims = [sd.nx as u32, sd.ny as u32, sd.nz as u32];
        let max3 = device.limits().max_texture_dimension_3d;
        if dims.iter().any(|&n| n == 0 || n > max3) {
            self.active = false;
            return;
        }
        if dims != self.dims {
            (self.grid, self.grid_view) = grid_texture(device, dims);
            self.dims = dims;
            self.bind_group = None;
        }
        let (temp, smoke) = (fluid.temperature_excess(), fluid.smoke());
        self.staging.resize(2 * temp.len(), 0);
        for ((out, &t), &s) in self.staging.chunks_exact_mut(2).zip(temp).zip(smoke) {
            out[0] = half::f16::from_f32(finite_or_zero(t)).to_bits();
            out[1] = half::f16::from_f32(finite_or_zero(s)).to_bits();
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.grid,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&self.staging),
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(4 * dims[0]), rows_per_image: Some(dims[1]) },
            wgpu::Extent3d { width: dims[0], height: dims[1], depth_or_array_layers: dims[2] },
        );
        let s = &self.settings;
        let o = domain.origin;
        let size = domain.size();
        let u = VolumeUniform {
            origin: [o.x, o.y, o.z, fluid.ambient()],
            size: [size.x, size.y, size.z, domain.scalar_dx() * s.step_cells.max(0.25)],
            fire: [s.emission_gain, s.flame_extinction, s.smoke_extinction, s.smoke_albedo],
            misc: [MAX_STEPS, s.flame_low, s.flame_high.max(s.flame_low + 1.0), 1.0],
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        self.active = true;
    }

    /// Forgets the bind group (call when the depth texture is recreated).
    pub fn invalidate(&mut self) {
        self.bind_group = None;
    }

    /// Draws the volume into an open pass over the HDR target (no depth attachment).
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        pass: &mut wgpu::RenderPass<'_>,
        globals: &wgpu::BindGroup,
        lut: &wgpu::TextureView,
        sampler: &wgpu::Sampler,
        depth: &wgpu::TextureView,
    ) {
        if !self.active {
            return;
        }
        let bg = self.bind_group.get_or_insert_with(|| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("volume"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&self.grid_view) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(lut) },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(depth) },
                ],
            })
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &*bg, &[]);
        pass.draw(0..3, 0..1);
    }
}

fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

fn grid_texture(device: &wgpu::Device, dims: [u32; 3]) -> (wgpu::Texture, wgpu::TextureView) {
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("fire grid (T - T_amb, smoke)"),
        size: wgpu::Extent3d { width: dims[0], height: dims[1], depth_or_array_layers: dims[2] },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format: wgpu::TextureFormat::Rg16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}
