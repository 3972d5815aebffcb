//! [`Renderer`]: draws a [`World`] with the passes of [`crate::passes`] into
//! any texture view (a window's surface or the offscreen target).
//!
//! Per frame: [`Renderer::update`] gathers and uploads the branch mesh with
//! its state, the leaves, the fire grids and the sparks (and advances glow and
//! sparks); [`Renderer::render`] writes the camera and encodes
//! sky → mesh → leaves → volume → sparks → bloom → composite.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use treefire::world::World;

use crate::camera::Camera;
use crate::error::RenderError;
use crate::glow::GlowParams;
use crate::gpu::{self, GrowBuffer};
use crate::passes::{
    bloom::BloomPass, composite::CompositePass, leaves::LeafPass, mesh::MeshPass, sky::SkyPass, sparks::SparkPass,
    volume::VolumePass,
};
use crate::scene_data::SceneData;
use crate::sparks::{Sparks, MAX_SPARKS};
use crate::{blackbody, passes};

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    sun: [f32; 4],
    viewport: [f32; 4],
    right: [f32; 4],
    up: [f32; 4],
}

/// Lighting of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Direction towards the sun (normalised when used).
    pub sun_direction: Vec3,
    /// Sun intensity, linear.
    pub sun_intensity: f32,
    /// Sky (ambient) intensity, linear.
    pub ambient: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        // A low evening sun: enough light to read the bark, dark enough for the fire to glow.
        Lighting { sun_direction: Vec3::new(0.6, 0.45, 0.5), sun_intensity: 1.1, ambient: 0.35 }
    }
}

/// Draws a [`World`]. Create once per device; call [`Renderer::update`] after
/// each simulation step (or each drawn frame) and [`Renderer::render`] to draw.
pub struct Renderer {
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    lut_view: wgpu::TextureView,
    lut_group: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    hdr: (wgpu::Texture, wgpu::TextureView),
    depth: (wgpu::Texture, wgpu::TextureView),
    size: (u32, u32),
    sky: SkyPass,
    mesh: MeshPass,
    leaves: LeafPass,
    volume: VolumePass,
    sparks_pass: SparkPass,
    bloom: BloomPass,
    composite: CompositePass,
    vertex_buffer: GrowBuffer,
    index_buffer: GrowBuffer,
    leaf_buffer: GrowBuffer,
    spark_buffer: GrowBuffer,
    index_count: u32,
    leaf_count: u32,
    spark_count: u32,
    data: SceneData,
    sparks: Option<Sparks>,
    time: f32,
    /// Lighting, applied at the next render.
    pub lighting: Lighting,
    /// Ember glow settings ([P17 §7.0.3]).
    pub glow: GlowParams,
}

impl Renderer {
    /// A renderer drawing `width` × `height` frames into views of `output_format`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        output_format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> Result<Renderer, RenderError> {
        check_size(device, width, height)?;
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[gpu::uniform_entry(0, wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT)],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let sampler = gpu::linear_sampler(device, "linear clamp");
        let lut_view = lut_texture(device, queue);
        let lut_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blackbody lut"),
            entries: &[gpu::texture_entry(0, wgpu::TextureViewDimension::D2), gpu::sampler_entry(1)],
        });
        let lut_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blackbody lut"),
            layout: &lut_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&lut_view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&sampler) },
            ],
        });
        let vb = wgpu::BufferUsages::VERTEX;
        let mut data = SceneData::default();
        data.sparks.reserve(MAX_SPARKS);
        Ok(Renderer {
            sky: SkyPass::new(device, &globals_layout),
            mesh: MeshPass::new(device, &globals_layout, &lut_layout),
            leaves: LeafPass::new(device, &globals_layout, &lut_layout),
            volume: VolumePass::new(device, &globals_layout),
            sparks_pass: SparkPass::new(device, &globals_layout, &lut_layout),
            bloom: BloomPass::new(device, &globals_layout, width, height),
            composite: CompositePass::new(device, &globals_layout, output_format),
            hdr: color_target(device, width, height),
            depth: depth_target(device, width, height),
            size: (width, height),
            globals,
            globals_group,
            lut_view,
            lut_group,
            sampler,
            vertex_buffer: GrowBuffer::new(device, "branch vertices", vb, 1 << 16),
            index_buffer: GrowBuffer::new(device, "branch indices", wgpu::BufferUsages::INDEX, 1 << 16),
            leaf_buffer: GrowBuffer::new(device, "leaves", vb, 1 << 14),
            spark_buffer: GrowBuffer::new(device, "sparks", vb, (MAX_SPARKS * 32) as u64),
            index_count: 0,
            leaf_count: 0,
            spark_count: 0,
            data,
            sparks: None,
            time: 0.0,
            lighting: Lighting::default(),
            glow: GlowParams::default(),
        })
    }

    /// Current render size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Volume (fire and smoke) settings.
    pub fn volume_settings(&mut self) -> &mut passes::volume::VolumeSettings {
        &mut self.volume.settings
    }

    /// Tonemap settings.
    pub fn tone_settings(&mut self) -> &mut passes::composite::ToneSettings {
        &mut self.composite.settings
    }

    /// Recreates the size-dependent targets. Sizes of 0 are ignored (a minimised window).
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if (width, height) == self.size || check_size(device, width, height).is_err() {
            return;
        }
        self.hdr = color_target(device, width, height);
        self.depth = depth_target(device, width, height);
        self.bloom.resize(device, width, height);
        self.volume.invalidate();
        self.composite.invalidate();
        self.size = (width, height);
    }

    /// Forgets the renderer-side state (glow, browning, sparks); call after a world is reset or replaced.
    pub fn reset(&mut self) {
        self.data = SceneData::default();
        self.data.sparks.reserve(MAX_SPARKS);
        self.sparks = None;
        self.time = 0.0;
    }

    /// Uploads the world's mesh, state, leaves and fire grids; advances glow
    /// and sparks by `dt` seconds (0 to re-upload without advancing).
    pub fn update(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, world: &World, dt: f32) {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        self.time += dt;
        if self.data.sync_layout(world) {
            self.index_buffer.write(device, queue, bytemuck::cast_slice(&self.data.indices));
            self.index_count = self.data.indices.len() as u32;
        }
        self.data.fill(world, dt, &self.glow);
        self.vertex_buffer.write(device, queue, bytemuck::cast_slice(&self.data.vertices));
        self.leaf_buffer.write(device, queue, bytemuck::cast_slice(&self.data.leaves));
        self.leaf_count = self.data.leaves.len() as u32;

        let sparks = self.sparks.get_or_insert_with(|| Sparks::new(world.sim.seed));
        sparks.step(world, dt);
        self.data.fill_sparks(sparks);
        self.spark_buffer.write(device, queue, bytemuck::cast_slice(&self.data.sparks));
        self.spark_count = self.data.sparks.len() as u32;

        self.volume.upload(device, queue, &world.fluid);
    }

    /// Draws the last uploaded world from `camera` into `target` (a view of the output format given to `new`,
    /// of the size given to `new` / `resize`).
    pub fn render(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, target: &wgpu::TextureView, camera: &Camera) {
        self.write_globals(queue, camera);
        self.bloom.write_params(queue);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("treefire") });
        {
            let mut pass = self.scene_pass(&mut encoder, true, "scene");
            self.sky.draw(&mut pass, &self.globals_group);
            let (vb, ib) = (&self.vertex_buffer.buffer, &self.index_buffer.buffer);
            self.mesh.draw(&mut pass, &self.globals_group, &self.lut_group, vb, ib, self.index_count);
            self.leaves.draw(
                &mut pass,
                &self.globals_group,
                &self.lut_group,
                &self.leaf_buffer.buffer,
                self.leaf_count,
            );
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("volume"),
                color_attachments: &[Some(color_attachment(&self.hdr.1, false))],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.volume.draw(device, &mut pass, &self.globals_group, &self.lut_view, &self.sampler, &self.depth.1);
        }
        {
            let mut pass = self.scene_pass(&mut encoder, false, "sparks");
            let sb = &self.spark_buffer.buffer;
            self.sparks_pass.draw(&mut pass, &self.globals_group, &self.lut_group, sb, self.spark_count);
        }
        self.bloom.encode(device, &mut encoder, &self.globals_group, &self.hdr.1, &self.sampler);
        self.composite.encode(
            device,
            queue,
            &mut encoder,
            &self.globals_group,
            &self.hdr.1,
            self.bloom.result(),
            &self.sampler,
            target,
        );
        queue.submit([encoder.finish()]);
    }

    /// A pass over the HDR colour and depth; `clear` starts a new frame.
    fn scene_pass<'e>(&self, encoder: &'e mut wgpu::CommandEncoder, clear: bool, label: &str) -> wgpu::RenderPass<'e> {
        let depth_load = if clear { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(&self.hdr.1, clear))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth.1,
                depth_ops: Some(wgpu::Operations { load: depth_load, store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    fn write_globals(&self, queue: &wgpu::Queue, camera: &Camera) {
        let (w, h) = (self.size.0 as f32, self.size.1 as f32);
        let vp = camera.view_proj(w / h);
        let view = camera.view();
        let inv_view = view.inverse();
        let right = inv_view.x_axis.truncate();
        let up = inv_view.y_axis.truncate();
        let eye = camera.eye();
        let l = &self.lighting;
        let sun = l.sun_direction.normalize_or(Vec3::Y);
        let g = Globals {
            view_proj: vp.to_cols_array_2d(),
            inv_view_proj: inverse_or_identity(vp).to_cols_array_2d(),
            eye: [eye.x, eye.y, eye.z, self.time],
            sun: [sun.x, sun.y, sun.z, l.sun_intensity],
            viewport: [w, h, 1.0 / w, 1.0 / h],
            right: [right.x, right.y, right.z, l.ambient],
            up: [up.x, up.y, up.z, 0.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
    }
}

fn inverse_or_identity(m: Mat4) -> Mat4 {
    let inv = m.inverse();
    if inv.is_finite() {
        inv
    } else {
        Mat4::IDENTITY
    }
}

fn color_attachment(view: &wgpu::TextureView, clear: bool) -> wgpu::RenderPassColorAttachment<'_> {
    let load = if clear { wgpu::LoadOp::Clear(wgpu::Color::BLACK) } else { wgpu::LoadOp::Load };
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
    }
}

/// Checks a render size against the device.
pub(crate) fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<(), RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::BadSize { width, height, max });
    }
    Ok(())
}

fn color_target(device: &wgpu::Device, w: u32, h: u32) -> (wgpu::Texture, wgpu::TextureView) {
    texture_2d(device, "hdr", w, h, gpu::HDR_FORMAT)
}

fn depth_target(device: &wgpu::Device, w: u32, h: u32) -> (wgpu::Texture, wgpu::TextureView) {
    texture_2d(device, "depth", w, h, gpu::DEPTH_FORMAT)
}

fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    w: u32,
    h: u32,
    format: wgpu::TextureFormat,
) -> (wgpu::Texture, wgpu::TextureView) {
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}

/// The blackbody LUT as a 256 × 1 half-float texture.
fn lut_texture(device: &wgpu::Device, queue: &wgpu::Queue) -> wgpu::TextureView {
    let lut = blackbody::lut();
    let texels: Vec<u16> =
        lut.iter().flat_map(|c| [c.x, c.y, c.z, 1.0]).map(|v| half::f16::from_f32(v).to_bits()).collect();
    let size = wgpu::Extent3d { width: lut.len() as u32, height: 1, depth_or_array_layers: 1 };
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blackbody lut"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(8 * lut.len() as u32), rows_per_image: Some(1) },
        size,
    );
    tex.create_view(&Default::default())
}
